"""Compiled helpers shared by the generated finite-volume kernels.

.. autosummary::
   :nosignatures:

   face_composition
"""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def face_composition(full, left, right, harmonic, face):
    """Composition of the face between cells ``left`` and ``right``.

    With ``harmonic`` every species' face value is the harmonic mean of its two
    neighbours, ``2 a b / (a + b)`` (zero when either is zero or negative), and
    the values are renormalised to sum to one. A species absent on either side
    of a face then has no mobility across it, which keeps every concentration
    inside [0, 1] (DESIGN.md section 4: the arithmetic mean was measured to push
    cells past 1). Otherwise the arithmetic mean is used.

    Args:
        full: Composition of all species, shape ``(n, cells)``.
        left: Index of the left cell.
        right: Index of the right cell.
        harmonic: Harmonic (True) or arithmetic (False) mean.
        face: Output array of length ``n``.
    """
    n = full.shape[0]
    total = 0.0
    for i in range(n):
        a = full[i, left]
        b = full[i, right]
        if harmonic:
            value = 2.0 * a * b / (a + b) if (a > 0.0 and b > 0.0) else 0.0
        else:
            value = 0.5 * (a + b)
        face[i] = value
        total += value
    if total > 0.0:
        for i in range(n):
            face[i] /= total
