"""Bands: runs along the drum axis where one species dominates.

A cell belongs to the species with the largest concentration there, provided
that concentration exceeds ``threshold`` (default: more than any other species,
i.e. the plain majority for two species at 1/2); cells where no species
exceeds it keep the species of the run they are in (hysteresis). Runs shorter
than ``min_width`` are absorbed into their neighbours, so that noise does not
count as bands. Bands touching the end walls count like any other.

For n species, :func:`nesting_index` measures bands within bands: the fraction
of band boundaries that separate species of neighbouring friction rank. A
perfectly nested pattern of three species (ranks ``1 2 3 2 1 2 3 ...``) has
index 1; species placed at random have 2/3 (three species) or 1/2 (four).

.. autosummary::
   :nosignatures:

   Band
   find_bands
   count_bands
   nesting_index
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class Band:
    """One band.

    Attributes:
        species: Index of the dominant species.
        start: Position of its left edge in m.
        end: Position of its right edge in m.
        purity: Mean concentration of the dominant species inside the band.
    """

    species: int
    start: float
    end: float
    purity: float

    @property
    def width(self) -> float:
        """float: Width in m."""
        return self.end - self.start


def full_composition(concentrations: np.ndarray) -> np.ndarray:
    """All ``n`` species from the ``n - 1`` evolved ones (``C_n = 1 - sum``).

    Args:
        concentrations: Shape ``(cells,)`` (two species) or ``(n - 1, cells)``.

    Returns:
        numpy.ndarray: Shape ``(n, cells)``.
    """
    c = np.atleast_2d(np.asarray(concentrations, dtype=float))
    return np.vstack([c, 1 - c.sum(axis=0)])


def find_bands(
    concentrations: np.ndarray,
    cell_width: float,
    *,
    threshold: float | None = None,
    min_width: float = 0.0,
) -> list[Band]:
    """The bands of a profile.

    Args:
        concentrations: Evolved concentrations, shape ``(cells,)`` or
            ``(n - 1, cells)`` (cell averages).
        cell_width: Cell width in m.
        threshold: Concentration a species must exceed to start a band; ``None``
            takes ``1/n`` (for two species: one half).
        min_width: Runs narrower than this (m) merge into their neighbours.

    Returns:
        list of Band: From the left wall to the right wall.
    """
    full = full_composition(concentrations)
    n, cells = full.shape
    if threshold is None:
        threshold = 1.0 / n
    if not 0 <= threshold < 1:
        raise ParameterError("bands.threshold", threshold, "a number in [0, 1)")
    if min_width < 0:
        raise ParameterError("bands.min_width", min_width, "a width >= 0 in m")
    leader = np.argmax(full, axis=0)
    strong = full[leader, np.arange(cells)] > threshold
    owner = np.empty(cells, dtype=int)
    current = leader[np.argmax(strong)] if strong.any() else leader[0]
    for j in range(cells):
        if strong[j]:
            current = leader[j]
        owner[j] = current
    # runs, then absorb narrow runs into the wider neighbour
    edges = np.flatnonzero(np.diff(owner)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [cells]])
    runs = [[int(owner[s]), int(s), int(e)] for s, e in zip(starts, ends, strict=True)]
    min_cells = min_width / cell_width
    changed = True
    while changed and len(runs) > 1:
        changed = False
        widths = [e - s for _, s, e in runs]
        k = int(np.argmin(widths))
        if widths[k] < min_cells:
            if k == 0:
                target = 1
            elif k == len(runs) - 1:
                target = k - 1
            else:
                target = k - 1 if widths[k - 1] >= widths[k + 1] else k + 1
            low, high = sorted((k, target))
            runs[low] = [runs[target][0], runs[low][1], runs[high][2]]
            del runs[high]
            # merge neighbours of the same species
            merged = [runs[0]]
            for run in runs[1:]:
                if run[0] == merged[-1][0]:
                    merged[-1][2] = run[2]
                else:
                    merged.append(run)
            runs = merged
            changed = True
    return [
        Band(species, s * cell_width, e * cell_width, float(full[species, s:e].mean()))
        for species, s, e in runs
    ]


def count_bands(concentrations: np.ndarray, cell_width: float, **kwargs) -> int:
    """Number of bands of a profile (see :func:`find_bands`).

    Args:
        concentrations: Evolved concentrations.
        cell_width: Cell width in m.
        **kwargs: ``threshold`` and ``min_width``.

    Returns:
        int: The number of bands.
    """
    return len(find_bands(concentrations, cell_width, **kwargs))


def nesting_index(bands: list[Band], frictions: tuple[float, ...]) -> float:
    """Fraction of band boundaries between species of neighbouring friction rank.

    Args:
        bands: Bands from :func:`find_bands`.
        frictions: Friction of each species (sets the ranks).

    Returns:
        float: In [0, 1]; 1 for perfectly nested bands within bands, ``nan``
        without boundaries.
    """
    rank = np.argsort(np.argsort(frictions))
    if len(bands) < 2:
        return float("nan")
    pairs = zip(bands[:-1], bands[1:], strict=True)
    steps = [abs(int(rank[a.species]) - int(rank[b.species])) for a, b in pairs]
    return float(np.mean([step == 1 for step in steps]))
