"""Compile generated C code to a shared library once, and keep it in a cache for later runs.

The refinement NLP's exact Hessian is generated as C by CasADi (``nlp.py``) and evaluated about 14 times
faster compiled than by CasADi's virtual machine.  ``shared_library(source)`` returns
the path of the library built from ``source``: from the cache when a run before built the same
source with the same compiler and flags, else compiled now (a few seconds) and stored.  When no C
compiler is found or the compilation fails, it returns None and the caller keeps CasADi's own
evaluation: the results are the same, only slower.

The cache is the directory ``$WMR_PYMOO_CACHE`` if that is set, else ``$XDG_CACHE_HOME/wmr_pymoo``
(``~/.cache/wmr_pymoo``); each library is named by the SHA-256 of its source, compiler, flags and machine,
and is written under a temporary name and renamed into place, so runs at the same time never load
a half-written file.  ``WMR_PYMOO_COMPILE=0`` (or ``no``, ``false``, ``off``) turns compilation off;
``CC`` names the compiler.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path
import platform
import shutil
import subprocess
import tempfile

#: Compiler flags.  -O1: the generated functions are small, one per sample of a span, called in a
#: loop (``nlp.TrajectoryNLP._sample_function``), which gcc 12 compiles in 3-5 s at -O1, for code
#: 2.5-3 times as fast as at -O0 (app5's Hessian 0.82 ms against 2.77; -O2 0.80 ms, compiled in 4.2 s).
#: The functions of a whole span, one straight block of about 10^5 statements, took 50 s or more at -O1.
FLAGS = ("-O1", "-shared", "-fPIC")

#: A compilation that takes longer than this (s) is abandoned (the caller falls back).
TIMEOUT = 300.0


def cache_dir() -> Path:
    """The directory of the compiled libraries (see the module docstring)."""
    if os.environ.get("WMR_PYMOO_CACHE"):
        return Path(os.environ["WMR_PYMOO_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "wmr_pymoo"


#: Values of ``WMR_PYMOO_COMPILE`` that turn compilation off (any case).
OFF = ("0", "no", "false", "off")


def compiler() -> str | None:
    """The C compiler: ``$CC`` if set, else the first of cc, gcc, clang on the PATH; None if none, or
    if ``WMR_PYMOO_COMPILE`` turns compilation off."""
    if os.environ.get("WMR_PYMOO_COMPILE", "1").strip().lower() in OFF:
        return None
    names = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    return None


def shared_library(source: str, name: str, link: tuple[str, ...] = ()) -> str | None:
    """The path of a shared library compiled from the C ``source`` (cached), or None.

    ``name`` only labels the file; ``link`` are the linker's arguments after the source (libraries,
    their directories).  None when there is no compiler, compilation is turned off, or the compiler
    failed or ran past ``TIMEOUT``.
    """
    cc = compiler()
    if cc is None:
        return None
    # the machine too: a home directory shared by machines of other architectures shares the cache
    key = hashlib.sha256("\0".join((source, os.path.basename(cc), platform.machine(), platform.system(), *FLAGS, *link))
                         .encode()).hexdigest()[:24]
    directory = cache_dir()
    target = directory / f"{name}-{key}.so"
    if target.is_file():
        return str(target)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=directory, prefix=".build-") as tmp:
            c_file, lib = Path(tmp) / f"{name}.c", Path(tmp) / f"{name}.so"
            c_file.write_text(source)
            subprocess.run([cc, *FLAGS, str(c_file), "-o", str(lib), *link, "-lm"], check=True, timeout=TIMEOUT,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            os.replace(lib, target)  # atomic: another run sees the whole file or none
    except (OSError, subprocess.SubprocessError):
        return None
    return str(target)
