"""Conversion of results to JSON-safe values, in one place for the store, the worker and the CLI."""

from __future__ import annotations

import math
import sys

__all__ = ["jsonable"]


def jsonable(value, *, nan_to_none: bool = False):
    """Recursively turn numpy arrays/scalars into Python lists/numbers, keys into str.

    With ``nan_to_none``, NaN and infinities become None (strict JSON has no NaN; a result file
    must load in any JSON reader).
    """
    # numpy values exist only once numpy is imported: looking it up instead of importing it keeps
    # the results layer (and `remeshbench --help`) free of numpy's import time
    np = sys.modules.get("numpy")
    if isinstance(value, dict):
        return {str(k): jsonable(v, nan_to_none=nan_to_none) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, nan_to_none=nan_to_none) for v in value]
    if np is not None and isinstance(value, np.ndarray):
        return jsonable(value.tolist(), nan_to_none=nan_to_none)
    if np is not None and isinstance(value, np.generic):
        value = value.item()
    if nan_to_none and isinstance(value, float) and not math.isfinite(value):
        return None
    return value
