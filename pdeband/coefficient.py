"""The companion module: segregation coefficients from the free surface (appendix A).

Grains of different friction flow down the free surface at different rates. A
slice of the drum whose mixture has a higher mean friction has a differently
shaped surface, so neighbouring slices have an axial slope ``y_z`` between
them, and the species that flows more readily runs down it. For two species,
with ``C`` the concentration of species ``a`` (the thesis takes the
low-friction species), this gives the thesis's axial equation

    dC/dt = D d/dz [ C (1 - C) dC/dz ],      D < 0 segregates,

with (eqs. A.23, A.31, A.37, A.38 in one form)

    D = P * sign * int_toe^shoulder [F(S; mu_a) - F(S; mu_b)] * n_z * (y_C / y_x) dx.

Here ``x`` runs along the chord in units of the drum radius and ``y_C = dy/dC``
is the sensitivity of the normalised surface height to ``C`` at fixed bed area
(the only reading under which ``D`` comes out in m^2/s). ``P`` is the flux
scale of the flowing layer (Bagnold ``B = 2 sqrt(phi g x0^5) / (5 lambda d)``,
Newton ``A = rho g x0^3 / (3 eta)``), ``F`` the species flux per unit ``P``
(Bagnold ``(S - mu)^(1/2) / (1 + S^2)^(1/4)``, Newton ``(1 + S^2)(S - mu)``),
``S`` the magnitude of the surface gradient and ``n_z`` the axial part of its
direction: ``S = y_x`` and ``n_z = 1`` to first order; to second order
(eqs. A.32 to A.35) ``S = y_x + y_z^2 / (2 y_x)`` and
``n_z = 1 / (1 + y_z^2 / (2 y_x^2))`` with ``y_z = R y_C dC/dz``.

The readings of the thesis that matter (see ``docs/coefficient.md``):

* ``flux_reading``: where the slope is below a species' friction no grain of it
  flows. ``"clipped"`` (default) takes ``sqrt(max(S - mu, 0))`` (Newton:
  ``max(S - mu, 0)``); ``"both-flow"`` integrates only where both species
  flow; ``"unclipped"`` is eq. A.23 / A.37 as printed (Newton only: the
  Bagnoldian square root has no real value there).
* ``direction``: eqs. A.2 / A.10 direct the Newtonian flux down the slope, eq.
  A.26 directs the Bagnoldian flux along the gradient. ``"as-printed"``
  (default) keeps each sign as printed (``sign = +1`` Newton, ``-1`` Bagnold);
  ``"downhill"`` directs both down the slope (``sign = +1``).
* ``sensitivity``: ``y_C`` from the exact sensitivity ODE (``"ode"``, default),
  from central finite differences of solved profiles (``"finite-difference"``),
  or from the axial surface profile of section 4.4 (``"axial-profile"``: the
  end-to-middle height difference over the end-to-middle concentration
  difference, uniform along the chord).

.. autosummary::
   :nosignatures:

   CoefficientSettings
   SegregationCoefficient
   CoefficientTable
   CoefficientCache
   layer_flux_scale
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import lru_cache

import numba as nb
import numpy as np
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator
from scipy.optimize import brentq, minimize_scalar

from .errors import ParameterError
from .parameters import STANDARD_GRAVITY, Mixture
from .surface import BagnoldSurface, FreeSurfaceModel, FreeSurfaceProfile, NewtonSurface

FLUX_READINGS = {
    "clipped": "no flow where the slope is below a species' friction: sqrt(max(S - mu, 0))",
    "both-flow": "integrate only where both species flow (slope above both frictions)",
    "unclipped": "Newtonian eqs. A.23/A.37 as printed, the flux linear in S - mu everywhere",
}
"""dict: Readings of the species flux where the slope is below a friction."""

DIRECTIONS = {
    "as-printed": "signs as printed: Newtonian flux down the slope (A.10), Bagnoldian along "
    "the gradient (A.26)",
    "downhill": "both fluxes directed down the slope (flips the sign of the Bagnoldian D)",
}
"""dict: Readings of the direction of the layer flux."""

SENSITIVITIES = {
    "ode": "exact sensitivity ODE for dy/dmu at fixed bed area",
    "finite-difference": "central differences of profiles solved at mu +- step",
    "axial-profile": "section 4.4: end-to-middle height difference over concentration difference",
}
"""dict: Sources of the surface sensitivity y_C."""


@dataclass(frozen=True)
class CoefficientSettings:
    """How segregation coefficients are computed.

    Args:
        order: 1 (eqs. A.23, A.31) or 2 (eqs. A.37, A.38, gradient-dependent).
        flux_reading: A key of :data:`FLUX_READINGS`.
        direction: A key of :data:`DIRECTIONS`.
        sensitivity: A key of :data:`SENSITIVITIES`.
        finite_difference_step: Step in the mean friction for
            ``"finite-difference"``; ``None`` takes ``rtol^(1/3)`` of the
            surface solver, which balances truncation and solver error.
        axial_height_difference: For ``"axial-profile"``: surface height at the
            end walls minus that at the middle of the drum, in m (eq. 4.36).
        axial_concentration_difference: For ``"axial-profile"``: concentration
            of species ``a`` at the end walls minus that at the middle.
        quadrature_nodes: Gauss-Legendre nodes per smooth piece of the integrand.
        sensitivity_steps: Steps of the RK4 integration of the sensitivity ODE.
        table_points: Initial nodes of the D(C) and D(g) tables.
        table_tolerance: Largest error of a table at the midpoints of its
            nodes, relative to the largest |D| of the table.
        rtol: Tolerance of the free-surface solver.
    """

    order: int = 1
    flux_reading: str = "clipped"
    direction: str = "as-printed"
    sensitivity: str = "ode"
    finite_difference_step: float | None = None
    axial_height_difference: float | None = None
    axial_concentration_difference: float = 1.0
    quadrature_nodes: int = 24
    sensitivity_steps: int = 1000
    table_points: int = 17
    table_tolerance: float = 5e-4
    rtol: float = 1e-10

    def __post_init__(self):
        if self.order not in (1, 2):
            raise ParameterError("coefficient.order", self.order, "1 or 2")
        for name, value, allowed in (
            ("coefficient.flux_reading", self.flux_reading, FLUX_READINGS),
            ("coefficient.direction", self.direction, DIRECTIONS),
            ("coefficient.sensitivity", self.sensitivity, SENSITIVITIES),
        ):
            if value not in allowed:
                raise ParameterError(name, value, f"one of {', '.join(allowed)}")
        for name, value, low in (
            ("coefficient.quadrature_nodes", self.quadrature_nodes, 2),
            ("coefficient.sensitivity_steps", self.sensitivity_steps, 16),
            ("coefficient.table_points", self.table_points, 5),
        ):
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise ParameterError(name, value, f"an integer >= {low}")
        step = self.finite_difference_step
        if step is not None and not (math.isfinite(step) and 0 < step < 0.1):
            raise ParameterError("coefficient.finite_difference_step", step, "a number in (0, 0.1)")
        if self.sensitivity == "axial-profile":
            height = self.axial_height_difference
            if height is None or not math.isfinite(height):
                raise ParameterError(
                    "coefficient.axial_height_difference", height,
                    "a finite height difference in m (needed by sensitivity 'axial-profile')",
                )
            difference = self.axial_concentration_difference
            if not (math.isfinite(difference) and difference != 0 and abs(difference) <= 1):
                raise ParameterError(
                    "coefficient.axial_concentration_difference", difference,
                    "a non-zero number in [-1, 1]",
                )
        if not (math.isfinite(self.table_tolerance) and 1e-8 <= self.table_tolerance <= 0.1):
            raise ParameterError(
                "coefficient.table_tolerance", self.table_tolerance, "a number in [1e-8, 0.1]"
            )
        if not 1e-14 <= self.rtol <= 1e-4:
            raise ParameterError("coefficient.rtol", self.rtol, "a number in [1e-14, 1e-4]")


def layer_flux_scale(model: FreeSurfaceModel) -> float:
    """Flux scale ``P`` of the flowing layer in m^2/s.

    Bagnold (eq. A.25): ``B = 2 sqrt(rho g x0^5) / (5 sqrt(A))`` with Bagnold's
    constant ``A = rho_m (lambda d)^2`` and ``rho = phi rho_m``, i.e.
    ``B = 2 sqrt(phi g x0^5) / (5 lambda d)``. Newton (eq. A.2):
    ``A = P0^3 / (3 eta (rho g)^2)`` with the base pressure ``P0 = rho g x0``,
    i.e. ``A = rho g x0^3 / (3 eta)``. Both equal ``K omega R^2 / 2`` with
    omega in rad/s; they do not depend on the rotation reading.

    Args:
        model: The free-surface model.

    Returns:
        float: ``P`` in m^2/s.
    """
    material = model.material
    depth = material.resolved_flowing_layer_depth(model.drum)
    if isinstance(model, BagnoldSurface):
        return (
            2 * math.sqrt(material.solid_fraction * STANDARD_GRAVITY * depth**5)
            / (5 * material.resolved_linear_concentration * material.grain_size)
        )
    if isinstance(model, NewtonSurface):
        return material.bulk_density * STANDARD_GRAVITY * depth**3 / (3 * material.viscosity)
    raise ParameterError("surface.model", type(model).__name__, "a Bagnold or Newton surface")


@nb.njit(cache=True)
def _slope_partials(x, y, friction, K, exponent):
    """Slope s of the surface and its partial derivatives ds/dy and ds/dmu."""
    w = (1.0 - x * x - y * y) / K
    q = w * w if exponent == 2 else w
    dq_dy = (2.0 * w if exponent == 2 else 1.0) * (-2.0 * y / K)
    s = (friction + q * math.sqrt(1.0 + friction * friction - q * q)) / (1.0 - q * q)
    g_s = (1.0 + s * friction) / (1.0 + s * s) ** 1.5  # d/ds of (s - mu)/sqrt(1 + s^2)
    return s, dq_dy / g_s, (1.0 + s * s) / (1.0 + s * friction)


@nb.njit(cache=True)
def _sensitivity_rhs(x, state, friction, K, exponent, out):
    s, s_y, s_mu = _slope_partials(x, state[0], friction, K, exponent)
    out[0] = s
    out[1] = s_y * state[1] + s_mu
    out[2] = s_y * state[2]


@nb.njit(cache=True)
def _integrate_sensitivity(x_shoulder, y_shoulder, x_toe, friction, K, exponent, steps):
    """RK4 from shoulder to toe of (y, dy/dmu at fixed shoulder, dy/dbeta).

    Returns arrays x, state (steps + 1, 3) and derivative (steps + 1, 3).
    """
    xs = np.linspace(x_shoulder, x_toe, steps + 1)
    state = np.zeros((steps + 1, 3))
    deriv = np.zeros((steps + 1, 3))
    angle = math.atan2(y_shoulder, x_shoulder)
    state[0, 0] = y_shoulder
    state[0, 1] = 0.0
    state[0, 2] = math.cos(angle) + friction * math.sin(angle)
    k1 = np.empty(3)
    k2 = np.empty(3)
    k3 = np.empty(3)
    k4 = np.empty(3)
    tmp = np.empty(3)
    for i in range(steps):
        h = xs[i + 1] - xs[i]
        x = xs[i]
        _sensitivity_rhs(x, state[i], friction, K, exponent, k1)
        deriv[i] = k1
        for j in range(3):
            tmp[j] = state[i, j] + 0.5 * h * k1[j]
        _sensitivity_rhs(x + 0.5 * h, tmp, friction, K, exponent, k2)
        for j in range(3):
            tmp[j] = state[i, j] + 0.5 * h * k2[j]
        _sensitivity_rhs(x + 0.5 * h, tmp, friction, K, exponent, k3)
        for j in range(3):
            tmp[j] = state[i, j] + h * k3[j]
        _sensitivity_rhs(x + h, tmp, friction, K, exponent, k4)
        for j in range(3):
            state[i + 1, j] = state[i, j] + h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])
    _sensitivity_rhs(xs[steps], state[steps], friction, K, exponent, k1)
    deriv[steps] = k1
    return xs, state, deriv


@dataclass(frozen=True)
class SurfaceSensitivity:
    """The surface and its sensitivity ``dy/dmu`` at fixed bed area.

    Attributes:
        profile: The free surface at the mean friction.
        method: How ``dy/dmu`` was obtained (a key of :data:`SENSITIVITIES`).
        x, y, slope, dy_dmu: Samples from toe to shoulder (normalised).
        shoulder_rate: ``d(beta)/d(mu)``, the shoulder's angular shift per
            unit friction that keeps the bed area (``nan`` if not computed).
    """

    profile: FreeSurfaceProfile
    method: str
    x: np.ndarray
    y: np.ndarray
    slope: np.ndarray
    dy_dmu: np.ndarray
    shoulder_rate: float
    _height: CubicHermiteSpline = field(repr=False, compare=False)
    _dy_dmu: object = field(repr=False, compare=False)
    _model: FreeSurfaceModel = field(repr=False, compare=False)

    def height(self, x: np.ndarray) -> np.ndarray:
        """Normalised height at ``x`` (from the sensitivity integration)."""
        return self._height(x)

    def surface_slope(self, x: np.ndarray) -> np.ndarray:
        """Slope ``y_x`` at ``x``, evaluated from the flux balance at ``y(x)``."""
        x = np.asarray(x, dtype=float)
        y = self._height(x)
        profile = self.profile
        exponent = self._model.flux_exponent
        w = (1 - x * x - y * y) / profile.K
        q = w**exponent
        mu = profile.mean_friction
        return (mu + q * np.sqrt(1 + mu * mu - q * q)) / (1 - q * q)

    def sensitivity(self, x: np.ndarray) -> np.ndarray:
        """``dy/dmu`` at fixed bed area at ``x`` (normalised by R)."""
        return self._dy_dmu(x)


def surface_sensitivity(
    model: FreeSurfaceModel, mean_friction: float, settings: CoefficientSettings
) -> SurfaceSensitivity:
    """Solve the surface at a mean friction and its sensitivity to the friction.

    Args:
        model: Free-surface model.
        mean_friction: Mean friction of the slice.
        settings: Method and resolution.

    Returns:
        SurfaceSensitivity: Surface and ``dy/dmu``.
    """
    profile = model.solve(mean_friction, rtol=settings.rtol)
    x_toe, _ = profile.toe
    x_shoulder, y_shoulder = profile.shoulder
    x, state, deriv = _integrate_sensitivity(
        x_shoulder, y_shoulder, x_toe, profile.mean_friction, profile.K,
        model.flux_exponent, settings.sensitivity_steps,
    )
    x, state, deriv = x[::-1].copy(), state[::-1].copy(), deriv[::-1].copy()
    y, slope = state[:, 0], deriv[:, 0]
    height = CubicHermiteSpline(x, y, slope)
    if settings.sensitivity == "finite-difference":
        step = settings.finite_difference_step or settings.rtol ** (1 / 3)
        upper = model.solve(mean_friction + step, rtol=settings.rtol)
        lower = model.solve(mean_friction - step, rtol=settings.rtol)

        def dy_dmu_function(points):
            return (upper.height(points) - lower.height(points)) / (2 * step)

        return SurfaceSensitivity(
            profile, settings.sensitivity, x, y, slope, dy_dmu_function(x), math.nan,
            height, dy_dmu_function, model,
        )
    # the shoulder moves so that d(area)/d(mu) = int (eta + beta' xi) dx = 0
    eta, xi = state[:, 1], state[:, 2]
    beta_rate = -_simpson(eta, x) / _simpson(xi, x)
    dy_dmu = eta + beta_rate * xi
    spline = CubicHermiteSpline(x, dy_dmu, deriv[:, 1] + beta_rate * deriv[:, 2])
    return SurfaceSensitivity(
        profile, "ode", x, y, slope, dy_dmu, beta_rate, height, spline, model
    )


def _simpson(values: np.ndarray, x: np.ndarray) -> float:
    """Composite Simpson rule on a uniform grid (odd or even number of points)."""
    n = len(values) - 1
    h = (x[-1] - x[0]) / n
    if n % 2:
        return _simpson(values[:-1], x[:-1]) + 0.5 * h * (values[-2] + values[-1])
    return h / 3 * (values[0] + values[-1] + 4 * values[1:-1:2].sum() + 2 * values[2:-1:2].sum())


@lru_cache(maxsize=64)
def _gauss_on_unit_interval(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1] after x = sin^2(pi t / 2).

    The substitution makes integrands with square-root behaviour at both ends
    of a piece (where a species starts or stops flowing) smooth in ``t``.
    """
    t, w = np.polynomial.legendre.leggauss(nodes)
    t = 0.5 * (t + 1)
    w = 0.5 * w
    return np.sin(0.5 * np.pi * t) ** 2, w * 0.5 * np.pi * np.sin(np.pi * t)


class SegregationCoefficient:
    """Segregation coefficients of a scene's mixture from its free surface.

    The free surface (and its sensitivity) is solved once per mean friction
    and cached; ``D``, the tables and ``K`` reuse it.

    Args:
        model: The free-surface model of the scene.
        frictions: Frictions ``(mu_a, mu_b)`` of the two species; ``C`` is the
            concentration of species ``a``.
        settings: Order, readings and resolutions.
    """

    def __init__(
        self,
        model: FreeSurfaceModel,
        frictions: tuple[float, float],
        settings: CoefficientSettings | None = None,
    ):
        self.model = model
        self.settings = settings or CoefficientSettings()
        mu_a, mu_b = (float(f) for f in frictions)
        for name, value in (("species[a].friction", mu_a), ("species[b].friction", mu_b)):
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(name, value, "a finite number > 0")
        if self.settings.flux_reading == "unclipped" and isinstance(model, BagnoldSurface):
            raise ParameterError(
                "coefficient.flux_reading", "unclipped",
                "'clipped' or 'both-flow' for the Bagnold model (its square root has no real "
                "value where the slope is below a friction)",
            )
        self.frictions = (mu_a, mu_b)
        self.flux_scale = layer_flux_scale(model)
        self._sensitivities: dict[float, SurfaceSensitivity] = {}

    @property
    def sign(self) -> int:
        """int: The direction reading's sign (``-1`` for the Bagnold model as printed)."""
        if self.settings.direction == "as-printed" and isinstance(self.model, BagnoldSurface):
            return -1
        return 1

    def mean_friction(self, concentration: float) -> float:
        """Mean friction ``C mu_a + (1 - C) mu_b`` of a slice (eq. 3.14)."""
        mu_a, mu_b = self.frictions
        return concentration * mu_a + (1 - concentration) * mu_b

    def sensitivity(self, concentration: float) -> SurfaceSensitivity:
        """Surface and ``dy/dmu`` of a slice of concentration ``C`` (cached).

        Args:
            concentration: Concentration of species ``a``.

        Returns:
            SurfaceSensitivity: The slice's surface and its sensitivity.
        """
        mu = self.mean_friction(concentration)
        key = round(mu, 15)
        if key not in self._sensitivities:
            self._sensitivities[key] = surface_sensitivity(self.model, mu, self.settings)
        return self._sensitivities[key]

    def _species_flux(self, S: np.ndarray, friction: float) -> np.ndarray:
        excess = S - friction
        if self.settings.flux_reading != "unclipped":
            excess = np.maximum(excess, 0.0)
        if isinstance(self.model, BagnoldSurface):
            return np.sqrt(excess) / (1 + S * S) ** 0.25
        return (1 + S * S) * excess

    def _check_concentration(self, concentration: float) -> float:
        c = float(concentration)
        if not (math.isfinite(c) and 0 <= c <= 1):
            raise ParameterError("concentration", concentration, "a number in [0, 1]")
        return c

    def surface_derivative(self, concentration: float, x: np.ndarray) -> np.ndarray:
        """``y_C = dy/dC`` at ``x`` (normalised by R), at fixed bed area.

        Args:
            concentration: Concentration of species ``a`` of the slice.
            x: Normalised abscissae on the chord.

        Returns:
            numpy.ndarray: ``y_C``.
        """
        mu_a, mu_b = self.frictions
        if self.settings.sensitivity == "axial-profile":
            radius = self.model.drum.radius
            value = self.settings.axial_height_difference / (
                radius * self.settings.axial_concentration_difference
            )
            return np.full_like(np.asarray(x, dtype=float), value)
        return self.sensitivity(concentration).sensitivity(x) * (mu_a - mu_b)

    def _integrand(self, concentration: float, gradient: float, x: np.ndarray) -> np.ndarray:
        sens = self.sensitivity(concentration)
        slope = sens.surface_slope(x)
        y_c = self.surface_derivative(concentration, x)
        S, direction = self._gradient_terms(slope, y_c, gradient)
        mu_a, mu_b = self.frictions
        flux = self._species_flux(S, mu_a) - self._species_flux(S, mu_b)
        if self.settings.flux_reading == "both-flow":
            flux = np.where(S > max(mu_a, mu_b), flux, 0.0)
        return flux * direction * y_c / slope

    def _gradient_terms(self, slope, y_c, gradient):
        if self.settings.order == 1 or gradient == 0:
            return slope, 1.0
        y_z = self.model.drum.radius * y_c * gradient
        ratio = y_z * y_z / (2 * slope * slope)
        return slope * (1 + ratio), 1 / (1 + ratio)

    def _breakpoints(self, concentration: float, gradient: float) -> np.ndarray:
        """Ends of the smooth pieces of the integrand.

        The toe, the shoulder, the inflection point, the local extrema of the
        effective slope ``S(x)``, and every point where ``S`` crosses one of
        the frictions (where a species starts or stops flowing). Between
        consecutive extrema ``S`` is monotone, so each crossing is bracketed.
        """
        sens = self.sensitivity(concentration)
        x0, x1 = sens.x[0], sens.x[-1]

        def effective(x):
            slope = sens.surface_slope(x)
            y_c = self.surface_derivative(concentration, x)
            return self._gradient_terms(slope, y_c, gradient)[0]

        grid = np.linspace(x0, x1, 257)
        S = effective(grid)
        turns = [x0, x1, sens.profile.inflection[0]]
        dS = np.diff(S)
        for i in np.nonzero(dS[:-1] * dS[1:] < 0)[0]:
            sign = 1.0 if dS[i] < 0 else -1.0  # minimum: minimise S; maximum: minimise -S
            result = minimize_scalar(
                lambda x, sign=sign: sign * float(effective(x)),
                bounds=(grid[i], grid[i + 2]), method="bounded", options={"xatol": 1e-14},
            )
            turns.append(result.x)
        turns = np.unique(np.array(turns))
        points = list(turns)
        values = effective(turns)
        for friction in self.frictions:
            excess = values - friction
            for i in np.nonzero(excess[:-1] * excess[1:] < 0)[0]:
                points.append(
                    brentq(lambda x, f=friction: float(effective(x) - f), turns[i], turns[i + 1],
                           xtol=1e-15)
                )
        return np.unique(np.array(points))

    def coefficient(self, concentration: float | None = None, gradient: float = 0.0) -> float:
        """The coefficient ``D`` of ``dC/dt = D d/dz[C(1 - C) dC/dz]`` in m^2/s.

        Args:
            concentration: Concentration of species ``a`` of the slice whose
                surface is used; ``None`` is not allowed here (give the mean).
            gradient: Axial gradient ``dC/dz`` in 1/m (second order only; the
                first-order ``D`` does not depend on it).

        Returns:
            float: ``D`` (negative segregates).
        """
        c = self._check_concentration(concentration)
        g = float(gradient)
        if not math.isfinite(g):
            raise ParameterError("gradient", gradient, "a finite number in 1/m")
        mu_a, mu_b = self.frictions
        if mu_a == mu_b:
            return 0.0
        t, w = _gauss_on_unit_interval(self.settings.quadrature_nodes)
        points = self._breakpoints(c, g)
        total = 0.0
        for a, b in zip(points[:-1], points[1:], strict=True):
            x = a + (b - a) * t
            total += (b - a) * float(np.dot(w, self._integrand(c, g, x)))
        return float(self.sign * self.flux_scale * total)

    def segregation_strength(self, concentration: float) -> float:
        """``K = -D / (mu_a - mu_b)^2`` of the mean-friction form, in m^2/s.

        Args:
            concentration: Concentration of species ``a``.

        Returns:
            float: ``K`` (positive segregates).
        """
        mu_a, mu_b = self.frictions
        if mu_a == mu_b:
            raise ParameterError("species.friction", self.frictions, "two different frictions")
        return -self.coefficient(concentration) / (mu_a - mu_b) ** 2

    def composition_table(self, points: int | None = None) -> CoefficientTable:
        """``D(C)`` tabulated over ``C`` in [0, 1] (first order).

        Each node solves the surface of a slice of that composition. Starting
        from ``points`` uniform nodes, intervals are halved until the table
        matches direct evaluation at every midpoint to
        ``settings.table_tolerance`` (relative to max |D|).

        Args:
            points: Initial number of nodes; defaults to ``settings.table_points``.

        Returns:
            CoefficientTable: The table.
        """
        n = points or self.settings.table_points
        key = ("D(C)", _model_key(self.model), self.frictions, self.settings, n)
        return COEFFICIENT_CACHE.lookup(key, lambda: CoefficientTable.adaptive(
            "concentration", self.coefficient, np.linspace(0.0, 1.0, n), "identity", 1.0,
            self.settings.table_tolerance,
        ))

    def gradient_scale(self, concentration: float) -> float:
        """Gradient ``g_s = 1 / (R max|y_C|)`` at which the axial slope reaches one.

        Args:
            concentration: Concentration of species ``a`` of the slice.

        Returns:
            float: ``g_s`` in 1/m.
        """
        c = self._check_concentration(concentration)
        y_c_max = float(np.max(np.abs(self.surface_derivative(c, self.sensitivity(c).x))))
        return 1.0 / (self.model.drum.radius * max(y_c_max, 1e-300))

    def gradient_table(
        self, concentration: float, points: int | None = None, max_ratio: float = 1e3
    ) -> CoefficientTable:
        """``D(g)`` tabulated over the gradient ``g = dC/dz >= 0`` (second order).

        ``D`` is even in ``g``. Nodes are in ``u = asinh(g / g_s)`` (see
        :meth:`gradient_scale`), refined adaptively like
        :meth:`composition_table`; beyond ``max_ratio * g_s`` the table is
        constant.

        Args:
            concentration: Concentration of species ``a`` of the slice.
            points: Initial number of nodes; defaults to ``settings.table_points``.
            max_ratio: Extent of the table in units of ``g_s``.

        Returns:
            CoefficientTable: The table.
        """
        if self.settings.order != 2:
            raise ParameterError("coefficient.order", self.settings.order, "2 for a D(g) table")
        n = points or self.settings.table_points
        c = self._check_concentration(concentration)
        key = ("D(g)", _model_key(self.model), self.frictions, self.settings, c, n, max_ratio)
        return COEFFICIENT_CACHE.lookup(key, lambda: CoefficientTable.adaptive(
            "gradient", lambda g: self.coefficient(c, g),
            np.linspace(0.0, math.asinh(max_ratio), n), "asinh", self.gradient_scale(c),
            self.settings.table_tolerance,
        ))


class CoefficientCache:
    """Process-wide memo of what the free surface gives: ``K`` and the tables.

    Keys are made of frozen inputs only (the surface model's class, drum,
    operation, material and reading; the species; the settings), so a hit
    returns the very value the computation would give. Sweeps hand the entries
    computed by one process to the others (:meth:`update`, :meth:`record`), so
    that a free surface is solved once per distinct set of surface parameters.

    Args:
        size: Number of entries kept (least recently used go first).
    """

    def __init__(self, size: int = 256):
        self.size = size
        self.entries: OrderedDict = OrderedDict()
        self.lock = threading.RLock()
        self.stats = {"hits": 0, "misses": 0}
        self._local = threading.local()

    def lookup(self, key: tuple, compute):
        """The cached value of ``key``, computed (and stored) on a miss."""
        with self.lock:
            found = key in self.entries
            if found:
                self.entries.move_to_end(key)
                value = self.entries[key]
                self.stats["hits"] += 1
        if not found:
            value = compute()
            with self.lock:
                self.entries[key] = value
                self.stats["misses"] += 1
                while len(self.entries) > self.size:
                    self.entries.popitem(last=False)
        record = getattr(self._local, "record", None)
        if record is not None:
            record[key] = value
        return value

    def update(self, entries: dict) -> None:
        """Add entries computed elsewhere (e.g. in another process)."""
        with self.lock:
            self.entries.update(entries)

    @contextlib.contextmanager
    def record(self):
        """Collect the entries looked up inside the block.

        Yields:
            dict: Key -> value of every lookup in the block.
        """
        previous = getattr(self._local, "record", None)
        recorded: dict = {}
        self._local.record = recorded
        try:
            yield recorded
        finally:
            self._local.record = previous


COEFFICIENT_CACHE = CoefficientCache()
"""The process-wide :class:`CoefficientCache`."""


def _model_key(model: FreeSurfaceModel) -> tuple:
    return (type(model).__name__, model.drum, model.operation, model.material, model.reading)


def mixture_segregation_strength(
    model: FreeSurfaceModel, mixture: Mixture, settings: CoefficientSettings | None = None
) -> float:
    """Segregation strength ``K`` of an n-species mixture (mean-friction form).

    For every pair of species ``(i, j)`` the two-species coefficient ``D_ij`` is
    computed on the surface of the whole mixture (solved once, at its mean
    friction) with the pair's frictions, and ``K_ij = -D_ij / (mu_i - mu_j)^2``.
    ``K`` is the mean of ``K_ij`` weighted by ``c_i c_j``; for two species it is
    ``-D / (mu_h - mu_l)^2`` exactly.

    Args:
        model: Free-surface model.
        mixture: The species.
        settings: Readings and resolution.

    Returns:
        float: ``K`` in m^2/s.
    """
    settings = settings or CoefficientSettings()
    key = ("K", _model_key(model), mixture, settings)
    return COEFFICIENT_CACHE.lookup(key, lambda: _mixture_strength(model, mixture, settings))


def _mixture_strength(model, mixture, settings) -> float:
    species = mixture.species
    mean = mixture.mean_friction
    total = weights = 0.0
    shared: dict[float, SurfaceSensitivity] = {}
    for i in range(len(species)):
        for j in range(i + 1, len(species)):
            mu_i, mu_j = species[i].friction, species[j].friction
            weight = species[i].fraction * species[j].fraction
            if mu_i == mu_j or weight == 0:
                continue
            pair = SegregationCoefficient(model, (mu_i, mu_j), settings)
            pair._sensitivities = shared  # one surface for all pairs
            c = (mean - mu_j) / (mu_i - mu_j)  # the pair's C with the mixture's mean friction
            total += weight * pair.segregation_strength(min(max(c, 0.0), 1.0))
            weights += weight
    if weights == 0:
        raise ParameterError("species.friction", mixture.frictions, "at least two frictions")
    return total / weights


@nb.njit(cache=True)
def _evaluate_table(u, nodes, coefficients):
    n = nodes.shape[0]
    if u <= nodes[0]:
        return coefficients[3, 0]
    if u >= nodes[n - 1]:
        t = nodes[n - 1] - nodes[n - 2]
        i = n - 2
    else:
        i = np.searchsorted(nodes, u, side="right") - 1
        t = u - nodes[i]
    return ((coefficients[0, i] * t + coefficients[1, i]) * t + coefficients[2, i]) * t + (
        coefficients[3, i]
    )


@dataclass(frozen=True)
class CoefficientTable:
    """A coefficient tabulated on nodes of a (transformed) variable.

    ``D(v)`` is a monotone piecewise-cubic (PCHIP) interpolant in ``u``:
    ``u = v`` (``"identity"``) or ``u = asinh(|v| / scale)`` (``"asinh"``, even
    in ``v``). Outside the nodes it is constant. :meth:`evaluator` gives a
    numba function for PDE kernels; the kernel never integrates over the
    surface.

    Attributes:
        variable: ``"concentration"`` or ``"gradient"``.
        nodes: Increasing nodes in ``u``.
        values: ``D`` at the nodes in m^2/s.
        transform: ``"identity"`` or ``"asinh"``.
        scale: Scale of the asinh transform (1/m for gradients).
        error: Largest relative error measured at the midpoints of the nodes
            against direct evaluation (relative to max |D|), when the table was
            built adaptively.
    """

    variable: str
    nodes: np.ndarray
    values: np.ndarray
    transform: str
    scale: float
    error: float = math.nan
    coefficients: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        spline = PchipInterpolator(self.nodes, self.values)
        object.__setattr__(self, "coefficients", np.ascontiguousarray(spline.c))

    def to_u(self, v: np.ndarray | float) -> np.ndarray:
        """The table variable ``u`` of ``v``."""
        v = np.asarray(v, dtype=float)
        if self.transform == "asinh":
            return np.arcsinh(np.abs(v) / self.scale)
        return v

    def from_u(self, u: np.ndarray | float) -> np.ndarray:
        """The physical variable ``v >= 0`` of ``u``."""
        u = np.asarray(u, dtype=float)
        return self.scale * np.sinh(u) if self.transform == "asinh" else u

    def __call__(self, v: np.ndarray | float) -> np.ndarray:
        """Evaluate the table (vectorised).

        Args:
            v: Concentration or gradient.

        Returns:
            numpy.ndarray: ``D`` in m^2/s.
        """
        u = np.clip(self.to_u(v), self.nodes[0], self.nodes[-1])
        i = np.clip(np.searchsorted(self.nodes, u, side="right") - 1, 0, len(self.nodes) - 2)
        t = u - self.nodes[i]
        c = self.coefficients
        return ((c[0, i] * t + c[1, i]) * t + c[2, i]) * t + c[3, i]

    def evaluator(self):
        """A numba-compiled ``D(v)`` for PDE kernels.

        Returns:
            callable: ``f(v) -> D``, jitted, closing over the table's arrays.
        """
        nodes = np.ascontiguousarray(self.nodes)
        coefficients = self.coefficients
        scale = float(self.scale)
        if self.transform == "asinh":

            @nb.njit
            def evaluate(v):
                return _evaluate_table(math.asinh(abs(v) / scale), nodes, coefficients)

        else:

            @nb.njit
            def evaluate(v):
                return _evaluate_table(v, nodes, coefficients)

        return evaluate

    def max_error(self, direct) -> float:
        """Largest error at the midpoints between nodes, relative to max |D|.

        Args:
            direct: Function of ``v`` evaluating ``D`` without the table.

        Returns:
            float: ``max |table - direct| / max |D|``.
        """
        mid_v = self.from_u(0.5 * (self.nodes[1:] + self.nodes[:-1]))
        exact = np.array([direct(v) for v in mid_v])
        scale = max(np.max(np.abs(self.values)), np.max(np.abs(exact)))
        return float(np.max(np.abs(self(mid_v) - exact)) / scale)

    @classmethod
    def adaptive(
        cls,
        variable: str,
        direct,
        u_nodes: np.ndarray,
        transform: str,
        scale: float,
        tolerance: float,
        max_nodes: int = 513,
    ) -> CoefficientTable:
        """Build a table, halving intervals until every midpoint is within tolerance.

        Args:
            variable: Name of the variable.
            direct: Function of the physical variable evaluating ``D``.
            u_nodes: Initial nodes in ``u``.
            transform: ``"identity"`` or ``"asinh"``.
            scale: Scale of the transform.
            tolerance: Allowed error at midpoints, relative to max |D|.
            max_nodes: Largest number of nodes.

        Returns:
            CoefficientTable: The table; its ``error`` is the largest midpoint
            error of the last check.
        """
        probe = cls(variable, np.array([0.0, 1.0]), np.zeros(2), transform, scale)
        known: dict[float, float] = {}

        def evaluate(points: np.ndarray) -> np.ndarray:
            for point in points:
                if point not in known:
                    known[point] = direct(float(probe.from_u(point)))
            return np.array([known[point] for point in points])

        u = np.asarray(u_nodes, dtype=float)
        values = evaluate(u)
        while True:
            table = cls(variable, u, values, transform, scale)
            mid_u = 0.5 * (u[1:] + u[:-1])
            exact = evaluate(mid_u)
            size = max(np.max(np.abs(values)), np.max(np.abs(exact)), 1e-300)
            errors = np.abs(table(probe.from_u(mid_u)) - exact) / size
            error = float(np.max(errors))
            bad = errors > tolerance
            if not bad.any() or len(u) + bad.sum() > max_nodes:
                return cls(variable, u, values, transform, scale, error)
            u = np.concatenate([u, mid_u[bad]])
            values = np.concatenate([values, exact[bad]])
            order = np.argsort(u)
            u, values = u[order], values[order]


__all__ = [
    "DIRECTIONS",
    "FLUX_READINGS",
    "SENSITIVITIES",
    "COEFFICIENT_CACHE",
    "CoefficientCache",
    "CoefficientSettings",
    "CoefficientTable",
    "SegregationCoefficient",
    "SurfaceSensitivity",
    "layer_flux_scale",
    "mixture_segregation_strength",
    "surface_sensitivity",
]
