"""Result files, written atomically (temporary file in the same folder, then rename), full precision.

Permissions follow the umask, as for a file opened by ``open(path, "w")`` (the temporary file
``tempfile`` makes would be 0600).  A temporary file is named ``.NAME.wmr-tmp-PID-XXXX.SUFFIX``; one
left by a process that no longer runs (killed while writing) is removed the next time ``NAME`` is
written.
"""
from __future__ import annotations

import glob
import json
import math
import os
from pathlib import Path
import tempfile
from contextlib import contextmanager

import numpy as np

from wmr_pymoo.validation import plain

#: Infix of every temporary file or folder this package makes beside a result.
TMP_INFIX = ".wmr-tmp-"


def current_umask() -> int:
    """The process's umask (read from /proc on Linux, else set and restored at once)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def apply_umask(path, folder: bool = False) -> None:
    """Give ``path`` the mode a new file (0666) or folder (0777) gets under the current umask."""
    os.chmod(path, (0o777 if folder else 0o666) & ~current_umask())


def pid_alive(pid: int) -> bool:
    """Whether a process with this id runs on this machine."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # it exists (another user's), or we cannot tell: keep its files
    return True


def _pid_of(name: str, prefix: str) -> int:
    try:
        return int(name[len(prefix):].split("-", 1)[0])
    except ValueError:
        return -1


def remove_stale_temporaries(path) -> list:
    """Remove the temporary files of ``path`` whose writing process is gone; return their paths."""
    path = Path(path)
    prefix = f".{path.name}{TMP_INFIX}"
    removed = []
    for name in glob.glob(glob.escape(str(path.parent / prefix)) + "*"):
        if not pid_alive(_pid_of(Path(name).name, prefix)):
            try:
                os.unlink(name)
                removed.append(Path(name))
            except (IsADirectoryError, PermissionError, FileNotFoundError):
                pass
    return removed


def check_output_file(path, option: str = "--output") -> Path:
    """``path`` as a ``Path`` if a file can be written there (not a folder, in an existing folder);
    else ``ValueError``, one line naming ``option``.  For the checks made before any work."""
    if path is None or str(path) == "":
        raise ValueError(f"{option}: expected a file name, got {plain(path)}")
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{option}: {p} is a folder, expected a file name")
    if not p.parent.is_dir():
        raise ValueError(f"{option}: folder {p.parent} does not exist")
    if not os.access(p.parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: cannot write in {p.parent} (permission denied)")
    return p


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``, else remove it.

    The temporary file keeps ``path``'s suffix, so writers that choose a format by the file name
    (matplotlib's ``savefig``, animation writers) behave as for ``path`` itself.  An existing folder
    at ``path`` is refused before anything is written.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a folder, expected a file name")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"{path}: folder {path.parent} does not exist")
    remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TMP_INFIX}{os.getpid()}-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        apply_umask(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` so that a reader never sees a partial file."""
    with atomic_output(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else repr(v)  # JSON has no inf/nan: write "inf" as a string
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def json_text(data, indent: int | None = 2) -> str:
    """JSON text with floats at full precision (Python's shortest round-trip repr); ``indent=None``
    writes it compact, through the json module's C encoder (about 10x faster than indented)."""
    return json.dumps(_jsonable(data), indent=indent) + "\n"


def write_json(path, data, indent: int | None = 2) -> Path:
    """JSON with floats at full precision (Python's shortest round-trip repr), written atomically."""
    return atomic_write_text(path, json_text(data, indent))


def format_float(x: float) -> str:
    return repr(float(x))


def write_csv(path, header, rows) -> Path:
    """CSV of numbers written with ``repr`` (round-trips exactly): the table as Python floats
    (``tolist``), whose C ``repr`` each value takes (the same text as ``format_float``; measured
    1.13x faster than formatting NumPy scalars one by one, the shortest round-trip itself the cost)."""
    lines = [",".join(header)]
    lines.extend(",".join(map(repr, row)) for row in np.asarray(rows, dtype=float).tolist())
    return atomic_write_text(path, "\n".join(lines) + "\n")
