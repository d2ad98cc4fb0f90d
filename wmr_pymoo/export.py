"""Result files, written atomically (temporary file in the same folder, then rename), full precision."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
import tempfile
from contextlib import contextmanager

import numpy as np


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``, else remove it.

    The temporary file keeps ``path``'s suffix, so writers that choose a format by the file name
    (matplotlib's ``savefig``, animation writers) behave as for ``path`` itself.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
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
    """CSV of numbers written with ``repr`` (round-trips exactly)."""
    lines = [",".join(header)]
    for row in np.asarray(rows, dtype=float):
        lines.append(",".join(format_float(v) for v in row))
    return atomic_write_text(path, "\n".join(lines) + "\n")
