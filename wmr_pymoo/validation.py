"""Checks of user-given numbers: one-line ``ValueError`` naming the parameter and the value."""
from __future__ import annotations

import numpy as np


def require_int(key: str, value, low: int) -> int:
    """``value`` as an int if it is an integer (not a bool) >= ``low``; else ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{key}: expected an integer >= {low}, got {value!r}")
    return int(value)
