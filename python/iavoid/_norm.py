"""Euclidean norms that neither overflow nor underflow in their squares."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from iavoid._native import norm as _native_norm

#: Below this a norm computed from squares may have lost bits to underflow.
_TINY = 1e-145


def norm(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sqrt(sum(v**2, axis=-1))``, the same bits where the squares are in range, and
    scaled by the largest component where they overflow (coordinates beyond ~1.3e154)
    or underflow, so 1e160-sized worlds keep finite, correct distances.

    >>> float(norm(np.array([3e200, 4e200]))) / 1e200, float(norm(np.array([3e-200, 4e-200])))
    (5.0, 5e-200)
    >>> norm(np.array([[3.0, 4.0], [0.0, 0.0]])).tolist()
    [5.0, 0.0]
    """
    v = np.asarray(v, dtype=np.float64)
    if v.ndim and 1 <= v.shape[-1] <= 3:
        # One native pass: the same sum in the same order (numpy adds a short axis
        # element by element), the rescue below per row.
        return _native_norm(v)
    with np.errstate(over="ignore", under="ignore"):
        d = np.sqrt((v * v).sum(axis=-1))
    if d.size == 0 or (_TINY <= d.min() and d.max() < np.inf):
        return np.asarray(d, dtype=np.float64)  # the common case: every square in range
    # Only a norm below _TINY or infinite can have lost bits: the rest stay as they are.
    suspect = np.flatnonzero((d < _TINY) | (d == np.inf))
    w = v.reshape(-1, v.shape[-1])[suspect]
    redo = np.isfinite(w).all(axis=-1) & np.any(w != 0, axis=-1)
    if np.any(redo):
        w, at = w[redo], suspect[redo]
        m = np.max(np.abs(w), axis=-1, keepdims=True)
        d = np.array(d, dtype=np.float64)
        d.reshape(-1)[at] = m[..., 0] * np.sqrt(np.sum((w / m) ** 2, axis=-1))
    return np.asarray(d, dtype=np.float64)
