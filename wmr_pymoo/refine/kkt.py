"""IPOPT's linear solver for the refinement's KKT systems: the constraint rows eliminated first.

IPOPT spends most of an iteration of the refinement's NLPs in MUMPS, factorizing an augmented system
of a few thousand rows (one slack and one multiplier per inequality row) for about 80 variables.
``kkt.c`` factorizes that system in block form instead: the slacks and the inequality rows with fixed
pivots (their pivots are signed by the barrier: no pivoting is needed, and the inertia IPOPT checks
is counted exactly), then the dense core of the variables and the equality rows by LAPACK's
Bunch-Kaufman LDL^T.  It takes HSL MA27's calling sequence, which IPOPT loads from a shared library
at run time, so IPOPT itself is unchanged: ``options(blas)`` returns the IPOPT options that select it.

The library is compiled once per machine and cached like the NLP's derivatives (``native``), linked
to the LAPACK that CasADi ships (``blas``: the path of CasADi's OpenBLAS).  Without a compiler, with
``WMR_PYMOO_COMPILE=0``, or when that library is missing, ``options`` returns nothing and IPOPT keeps
MUMPS: the same solutions up to rounding (IPOPT's paths differ by a few iterations), only slower.
"""
from __future__ import annotations

import ctypes
from importlib import resources
import os

from wmr_pymoo.refine import native

#: IPOPT options once the library is built: MA27's calling sequence from ``hsllib``; no MC19
#: scaling (an HSL routine the library does not provide).
SELECT = {"ipopt.linear_solver": "ma27", "ipopt.linear_system_scaling": "none"}

#: The library's entry points (MA27's, with the Fortran compilers' trailing underscore).
ENTRIES = ("ma27id_", "ma27ad_", "ma27bd_", "ma27cd_")


def source() -> str:
    """The C source of the solver (``kkt.c``, beside this module)."""
    return resources.files("wmr_pymoo.refine").joinpath("kkt.c").read_text()


def library(blas: str) -> str | None:
    """Path of the compiled solver linked to the LAPACK library at path ``blas`` (from the cache after
    the first time), or None: no compiler, compilation turned off, no such ``blas``, or a library
    that does not load or lacks MA27's entry points (a damaged cache file)."""
    if not os.path.isfile(blas):
        return None
    directory, name = os.path.split(os.path.realpath(blas))
    path = native.shared_library(source(), "kkt", link=(f"-L{directory}", f"-l:{name}", f"-Wl,-rpath,{directory}"))
    if path is None:
        return None
    try:
        lib = ctypes.CDLL(path)
        for entry in ENTRIES:
            getattr(lib, entry)
    except (OSError, AttributeError):
        return None
    return path


#: The largest dense core (variables plus equality rows) the solver is chosen for: its LDL^T costs
#: core^3 / 3 flops a factorization (110 on the shipped scenes: 0.4 Mflop), which beyond this size
#: (7e7 flops, some 20 ms) would outweigh what eliminating the rows saves; MUMPS keeps such NLPs.
MAX_CORE = 600


def options(blas: str, core: int = 0) -> dict:
    """IPOPT options that select the solver for an NLP whose variables and equality rows number
    ``core`` (empty: keep MUMPS; see the module docstring and ``MAX_CORE``)."""
    if core > MAX_CORE:
        return {}
    path = library(blas)
    return dict(SELECT, **{"ipopt.hsllib": path}) if path else {}
