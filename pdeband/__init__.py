"""pdeband: axial segregation of granular mixtures in rotating drums, with py-pde.

The package follows the data flow scene -> parameters -> free surface ->
coefficient -> PDE -> solve -> storage -> analysis -> pictures. This release
provides the drum parameters and the free-surface models of the thesis's
chapter 3.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from .errors import InfeasibleSurfaceError, ParameterError, PdebandError
from .parameters import Drum, Material, Mixture, Operation, Species, critical_speed
from .surface import BagnoldSurface, FreeSurfaceProfile, NewtonSurface, make_surface_model

try:
    __version__ = version("pdeband")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = [
    "BagnoldSurface",
    "Drum",
    "FreeSurfaceProfile",
    "InfeasibleSurfaceError",
    "Material",
    "Mixture",
    "NewtonSurface",
    "Operation",
    "ParameterError",
    "PdebandError",
    "Species",
    "critical_speed",
    "make_surface_model",
]
