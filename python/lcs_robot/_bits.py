"""Binary inputs as the engine reads them: a row of 0/1 features is one
int, feature ``i`` in bit ``i`` (the engine's ``Message``, bit 0 first)."""

from __future__ import annotations

from typing import Any, List, Sequence

import numpy as np

#: The widest input the engine's messages hold.
MAX_BITS = 32


def binary_matrix(X: Any) -> np.ndarray:
    """``X`` as a 2-D ``uint8`` array of 0s and 1s; ``ValueError`` otherwise."""
    array = np.asarray(X)
    if array.ndim != 2:
        raise ValueError(f"X must be 2-D (samples x features), not of shape {array.shape}")
    if array.shape[0] == 0:
        raise ValueError("X holds no samples")
    if not 1 <= array.shape[1] <= MAX_BITS:
        raise ValueError(f"X has {array.shape[1]} features: the engine takes 1 to {MAX_BITS} binary inputs")
    if array.dtype.kind not in "biuf" or not np.isin(array, (0, 1)).all():
        raise ValueError("X must hold only 0 and 1 (or booleans): classifier conditions are binary")
    return array.astype(np.uint8)


def pack_rows(X: np.ndarray) -> List[int]:
    """Each row of a binary matrix as one int, feature ``i`` in bit ``i``."""
    weights = np.left_shift(np.uint64(1), np.arange(X.shape[1], dtype=np.uint64))
    return (X.astype(np.uint64) * weights).sum(axis=1).tolist()


def pack(observation: Sequence[int]) -> int:
    """One observation (a sequence of 0/1) as an int, bit ``i`` its ``i``-th value."""
    bits = 0
    for position, value in enumerate(observation):
        if value not in (0, 1):
            raise ValueError(f"observation {list(observation)!r}: its values must be 0 or 1")
        bits |= int(value) << position
    return bits


def unpack_rows(rows: Sequence[int], width: int) -> np.ndarray:
    """The inverse of :func:`pack_rows`: each int as ``width`` 0/1 features."""
    ints = np.asarray(rows, dtype=np.uint64)[:, None]
    return ((ints >> np.arange(width, dtype=np.uint64)) & np.uint64(1)).astype(np.uint8)
