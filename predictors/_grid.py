"""The random walk MMAE banks put on their grid of designs (heights x modal frequencies)."""

from __future__ import annotations

import numpy as np


def grid_hop(p: np.ndarray, grid_shape: tuple[int, int], hop: float, hs_hop: float | None = None) -> np.ndarray:
    """One step of a random walk on a 2-D grid of designs (reflecting ends), along each axis.

    p (N, L F) probabilities, heights major; p_i <- (1 - 2e) p_i + e (p_{i-1} + p_{i+1})
    along the modal frequencies (e = ``hop``) and the heights (e = ``hs_hop``, default hop).
    """
    L, F = grid_shape
    cells = p.reshape(-1, L, F)
    for axis, e, size in ((2, hop, F), (1, hop if hs_hop is None else hs_hop, L)):
        if e <= 0 or size < 2:
            continue
        first = np.take(cells, [0], axis=axis)
        last = np.take(cells, [size - 1], axis=axis)
        left = np.concatenate([first, np.take(cells, range(size - 1), axis=axis)], axis=axis)
        right = np.concatenate([np.take(cells, range(1, size), axis=axis), last], axis=axis)
        cells = (1 - 2 * e) * cells + e * (left + right)
    return cells.reshape(len(p), -1)
