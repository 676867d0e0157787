"""Axial segregation PDEs for two, three, four and n species.

One implementation, :class:`SegregationPDE`, for any number of species; the
named classes below only fix the number of species.

.. autosummary::
   :nosignatures:

   SegregationPDE
   BinarySegregationPDE
   TernarySegregationPDE
   QuaternarySegregationPDE
   MODELS
"""

from __future__ import annotations

from ..solver import StiffSolver  # noqa: F401 - registers the solver "stiff" with py-pde
from .base import MODELS, SegregationPDE, concentration_bounds


class _FixedSpeciesPDE(SegregationPDE):
    """A :class:`SegregationPDE` for a fixed number of species."""

    species: int = 0

    def __init__(self, frictions, **kwargs):
        frictions = tuple(frictions)
        if len(frictions) != self.species:
            from ..errors import ParameterError

            raise ParameterError(
                "frictions", frictions, f"{self.species} frictions for {type(self).__name__}"
            )
        super().__init__(frictions, **kwargs)


class BinarySegregationPDE(_FixedSpeciesPDE):
    """Two species: the state is one ScalarField, the concentration of the first."""

    species = 2


class TernarySegregationPDE(_FixedSpeciesPDE):
    """Three species: a FieldCollection of the first two concentrations."""

    species = 3


class QuaternarySegregationPDE(_FixedSpeciesPDE):
    """Four species: a FieldCollection of the first three concentrations."""

    species = 4


__all__ = [
    "MODELS",
    "BinarySegregationPDE",
    "QuaternarySegregationPDE",
    "SegregationPDE",
    "TernarySegregationPDE",
    "concentration_bounds",
]
