"""Free surface of the drum's cross-section (thesis chapter 3).

In the rolling regime the bed rises in solid-body rotation and flows back down
a thin layer at its surface. At steady state the flux down the layer balances
the flux of the rotating bed beneath each point of the surface. In coordinates
normalised by the drum radius, with ``x`` horizontal, ``y`` up, the drum
turning counter-clockwise (bed rising on the right) and ``s = dy/dx`` the local
slope, both models read

    K^(1/p) * [(s - mu) / sqrt(1 + s^2)]^(1/p) = 1 - x^2 - y^2,

with ``p = 2`` for the Bagnoldian surface (eqs. 3.4, 3.5) and ``p = 1`` for the
Newtonian surface (eqs. 3.6, 3.7). Solved for the slope,

    s = (mu + q sqrt(1 + mu^2 - q^2)) / (1 - q^2),   q = ((1 - x^2 - y^2) / K)^p,

an ordinary differential equation ``y' = s(x, y)``. The surface starts at the
shoulder on the drum wall (where the flux vanishes and the slope equals the
friction ``mu``), runs down to the toe on the wall, and the shoulder is placed
so that the bed below the surface has the area ``fill * pi`` (eq. 3.13 read as
the area of the bed; see ``docs/free-surface.md``). A real slope exists only
while ``q < 1``: below a critical ``K`` no surface holds the requested bed, and
:class:`~pdeband.errors.InfeasibleSurfaceError` says so.

.. autosummary::
   :nosignatures:

   FreeSurfaceProfile
   FreeSurfaceModel
   BagnoldSurface
   NewtonSurface
   make_surface_model
   ROTATION_READINGS
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numba as nb
import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from .errors import InfeasibleSurfaceError, ParameterError
from .parameters import STANDARD_GRAVITY, Drum, Material, Operation

ROTATION_READINGS = {
    "as-printed": "omega in rad/s in the flux coefficient K, as eqs. 3.5 and 3.7 are printed",
    "omega-rev-per-s": (
        "omega in revolutions per second in K (K is 2 pi times the printed value); "
        "the only reading under which the thesis's Table 3.1 has a free surface"
    ),
}
"""dict: Readings of how the rotation rate enters ``K`` (DESIGN.md section 2.3)."""

SLOPE_LIMIT = 1e6
"""Slope beyond which a profile counts as vertical, i.e. broken down (q -> 1)."""

# status codes of the compiled integrator
_OK, _BREAKDOWN, _NO_INTERIOR, _TOO_MANY_STEPS = 0, 1, 2, 3
_MAX_STEPS = 200_000

# Dormand-Prince 5(4) tableau
_A21 = 1 / 5
_A31, _A32 = 3 / 40, 9 / 40
_A41, _A42, _A43 = 44 / 45, -56 / 15, 32 / 9
_A51, _A52, _A53, _A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
_A61, _A62, _A63, _A64, _A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
_B1, _B3, _B4, _B5, _B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
_E1, _E3, _E4, _E5, _E6, _E7 = (
    71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40,
)
_C2, _C3, _C4, _C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9


@nb.njit(cache=True)
def _slope(x, y, friction, K, exponent):
    """Slope of the free surface at (x, y); NaN where no real slope exists."""
    flux = (1.0 - x * x - y * y) / K
    q = flux * flux if exponent == 2 else flux
    if q >= 1.0:
        return np.nan
    s = (friction + q * math.sqrt(1.0 + friction * friction - q * q)) / (1.0 - q * q)
    if s > SLOPE_LIMIT:
        return np.nan
    return s


@nb.njit(cache=True)
def _step(x, y, a, h, friction, K, exponent):
    """One Dormand-Prince step for (y, area); returns y, a, error estimates, slope."""
    s1 = _slope(x, y, friction, K, exponent)
    k1, m1 = s1, 0.5 * (x * s1 - y)
    xs = x + _C2 * h
    ys = y + h * _A21 * k1
    s2 = _slope(xs, ys, friction, K, exponent)
    k2 = s2  # the area's second stage has weight zero in both solutions
    xs = x + _C3 * h
    ys = y + h * (_A31 * k1 + _A32 * k2)
    s3 = _slope(xs, ys, friction, K, exponent)
    k3, m3 = s3, 0.5 * (xs * s3 - ys)
    xs = x + _C4 * h
    ys = y + h * (_A41 * k1 + _A42 * k2 + _A43 * k3)
    s4 = _slope(xs, ys, friction, K, exponent)
    k4, m4 = s4, 0.5 * (xs * s4 - ys)
    xs = x + _C5 * h
    ys = y + h * (_A51 * k1 + _A52 * k2 + _A53 * k3 + _A54 * k4)
    s5 = _slope(xs, ys, friction, K, exponent)
    k5, m5 = s5, 0.5 * (xs * s5 - ys)
    xs = x + h
    ys = y + h * (_A61 * k1 + _A62 * k2 + _A63 * k3 + _A64 * k4 + _A65 * k5)
    s6 = _slope(xs, ys, friction, K, exponent)
    k6, m6 = s6, 0.5 * (xs * s6 - ys)
    y_new = y + h * (_B1 * k1 + _B3 * k3 + _B4 * k4 + _B5 * k5 + _B6 * k6)
    a_new = a + h * (_B1 * m1 + _B3 * m3 + _B4 * m4 + _B5 * m5 + _B6 * m6)
    s7 = _slope(xs, y_new, friction, K, exponent)
    k7, m7 = s7, 0.5 * (xs * s7 - y_new)
    err_y = h * (_E1 * k1 + _E3 * k3 + _E4 * k4 + _E5 * k5 + _E6 * k6 + _E7 * k7)
    err_a = h * (_E1 * m1 + _E3 * m3 + _E4 * m4 + _E5 * m5 + _E6 * m6 + _E7 * m7)
    return y_new, a_new, err_y, err_a, s7


@nb.njit(cache=True)
def _integrate_profile(shoulder_angle, friction, K, exponent, rtol, max_step, xs, ys, ss):
    """Integrate the surface from the shoulder down to the toe.

    Args:
        shoulder_angle: Polar angle of the shoulder on the unit circle.
        friction: Mean friction ``mu``.
        K: Flux coefficient.
        exponent: 2 (Bagnold) or 1 (Newton).
        rtol: Relative (and absolute) error tolerance per step.
        max_step: Largest step in x.
        xs, ys, ss: Arrays receiving the accepted nodes (x, y, slope); their
            length bounds how many nodes are stored.

    Returns:
        tuple: status, number of stored nodes, enclosed bed area (normalised by
        R^2), toe angle.
    """
    capacity = xs.shape[0]
    x = math.cos(shoulder_angle)
    y = math.sin(shoulder_angle)
    a = 0.0
    n = 0
    if capacity > 0:
        xs[0], ys[0], ss[0] = x, y, friction
        n = 1
    h = -min(max_step, 1e-3)
    inside = False
    for _ in range(_MAX_STEPS):
        y_new, a_new, err_y, err_a, s_new = _step(x, y, a, h, friction, K, exponent)
        if not (math.isfinite(y_new) and math.isfinite(s_new)):
            h *= 0.25
            if abs(h) < 1e-13:
                return _BREAKDOWN, n, a, 0.0
            continue
        scale_y = rtol * (1.0 + max(abs(y), abs(y_new)))
        scale_a = rtol * (1.0 + max(abs(a), abs(a_new)))
        err = max(abs(err_y) / scale_y, abs(err_a) / scale_a)
        if err > 1.0:
            h *= max(0.2, 0.9 * err ** -0.2)
            continue
        x_new = x + h
        r2 = x_new * x_new + y_new * y_new
        if r2 >= 1.0:
            if not inside:
                return _NO_INTERIOR, n, a, 0.0
            # the toe lies inside this step: find the step length that ends on the wall
            lo, hi = 0.0, h
            g_lo = x * x + y * y - 1.0
            g_hi = r2 - 1.0
            for _ in range(100):
                trial = hi - g_hi * (hi - lo) / (g_hi - g_lo)
                if not (min(lo, hi) < trial < max(lo, hi)):
                    trial = 0.5 * (lo + hi)
                yt, at, _e1, _e2, st = _step(x, y, a, trial, friction, K, exponent)
                xt = x + trial
                g = xt * xt + yt * yt - 1.0
                if g < 0:
                    lo, g_lo = trial, g
                else:
                    hi, g_hi = trial, g
                if abs(g) < 1e-15 or abs(hi - lo) < 1e-15:
                    break
            x, y, a, s_new = xt, yt, at, st
            if n < capacity:
                xs[n], ys[n], ss[n] = x, y, s_new
                n += 1
            return _OK, n, a, math.atan2(y, x)
        inside = True
        x, y, a = x_new, y_new, a_new
        if n < capacity:
            xs[n], ys[n], ss[n] = x, y, s_new
            n += 1
        factor = 5.0 if err == 0 else min(5.0, max(0.2, 0.9 * err ** -0.2))
        h = max(h * factor, -max_step)
    return _TOO_MANY_STEPS, n, a, 0.0


def _bed_area(line_area: float, shoulder_angle: float, toe_angle: float) -> float:
    """Bed area from the line integral along the surface and the wall arc (Green)."""
    if toe_angle > shoulder_angle:
        toe_angle -= 2 * math.pi
    return 0.5 * (shoulder_angle - toe_angle) + line_area


@dataclass(frozen=True)
class FreeSurfaceProfile:
    """A solved free surface: the profile ``y(x)`` from toe to shoulder.

    Coordinates are normalised by the drum radius (``x``, ``y``) or in metres
    (``X``, ``Y``); the drum turns counter-clockwise, the shoulder is on the
    right, the toe on the left, and the origin is the drum's axis.

    Attributes:
        model: ``"bagnold"`` or ``"newton"``.
        reading: The rotation reading used for ``K`` (see ``ROTATION_READINGS``).
        radius: Drum radius ``R`` in m.
        mean_friction: Mean friction ``mu`` the surface was solved for.
        K: Flux coefficient of eq. 3.5 or 3.7.
        fill: The requested dilated filling fraction.
        shoulder_angle: Polar angle of the shoulder in rad.
        nodes_x, nodes_y, nodes_slope: Solver nodes, ordered by increasing x.
        rtol: Solver tolerance.
    """

    model: str
    reading: str
    radius: float
    mean_friction: float
    K: float
    fill: float
    shoulder_angle: float
    nodes_x: np.ndarray
    nodes_y: np.ndarray
    nodes_slope: np.ndarray
    rtol: float

    @cached_property
    def _spline(self) -> CubicHermiteSpline:
        return CubicHermiteSpline(self.nodes_x, self.nodes_y, self.nodes_slope)

    def height(self, x: np.ndarray | float) -> np.ndarray:
        """Normalised height ``y(x)``; outside the chord the end tangents continue.

        Args:
            x: Normalised abscissa(e).

        Returns:
            numpy.ndarray: ``y`` at ``x``.
        """
        x = np.asarray(x, dtype=float)
        x0, x1 = self.nodes_x[0], self.nodes_x[-1]
        inside = np.clip(x, x0, x1)
        y = self._spline(inside)
        return y + self.mean_friction * (x - inside)

    def slope(self, x: np.ndarray | float) -> np.ndarray:
        """Slope ``dy/dx`` at normalised abscissa(e) ``x`` (clipped to the chord).

        Args:
            x: Normalised abscissa(e).

        Returns:
            numpy.ndarray: The slope.
        """
        x = np.clip(np.asarray(x, dtype=float), self.nodes_x[0], self.nodes_x[-1])
        return self._spline(x, 1)

    def sample(self, points: int = 401) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The profile on ``points`` evenly spaced abscissae from toe to shoulder.

        Args:
            points: Number of points.

        Returns:
            tuple: Normalised ``x``, ``y`` and the slope.
        """
        x = np.linspace(self.nodes_x[0], self.nodes_x[-1], points)
        return x, self.height(x), self.slope(x)

    def sample_m(self, points: int = 401) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The profile in metres on ``points`` evenly spaced abscissae.

        Args:
            points: Number of points.

        Returns:
            tuple: ``X`` and ``Y`` in m and the slope (dimensionless).
        """
        x, y, s = self.sample(points)
        return x * self.radius, y * self.radius, s

    @property
    def toe(self) -> tuple[float, float]:
        """tuple: Normalised (x, y) of the toe, the lower end of the surface."""
        return float(self.nodes_x[0]), float(self.nodes_y[0])

    @property
    def shoulder(self) -> tuple[float, float]:
        """tuple: Normalised (x, y) of the shoulder, the upper end of the surface."""
        return float(self.nodes_x[-1]), float(self.nodes_y[-1])

    @cached_property
    def inflection(self) -> tuple[float, float]:
        """tuple: Normalised (x, y) of the inflection point.

        The slope grows with the flux ``1 - r^2``, so it is largest, and the
        curvature changes sign, where the surface comes closest to the axis:
        where ``x + y y' = 0``.
        """
        def radial(x):
            return x + self.height(x) * self.slope(x)

        x0, x1 = self.nodes_x[0], self.nodes_x[-1]
        x_i = brentq(radial, x0, x1, xtol=1e-14)
        return float(x_i), float(self.height(x_i))

    @property
    def max_slope(self) -> float:
        """float: The largest slope of the profile (at the inflection point)."""
        return float(self.slope(self.inflection[0]))

    @property
    def max_slope_at(self) -> float:
        """float: Normalised x of the largest slope."""
        return self.inflection[0]

    def _chord_frame(self, points: int = 4001):
        """Profile in chord coordinates: along-chord u and signed normal v (up > 0)."""
        x, y, _ = self.sample(points)
        (xt, yt), (xs, ys) = self.toe, self.shoulder
        length = math.hypot(xs - xt, ys - yt)
        ex, ey = (xs - xt) / length, (ys - yt) / length
        u = (x - xt) * ex + (y - yt) * ey
        v = -(x - xt) * ey + (y - yt) * ex
        return u, v, length, (ex, ey)

    @property
    def inflection_offset(self) -> float:
        """float: Signed distance of the inflection point from the chord, over R.

        Positive above the chord. A profile that is odd about its inflection
        point crosses the chord there (section 3.6), giving zero.
        """
        (xt, yt), (xs, ys) = self.toe, self.shoulder
        xi, yi = self.inflection
        length = math.hypot(xs - xt, ys - yt)
        return float((-(xi - xt) * (ys - yt) + (yi - yt) * (xs - xt)) / length)

    @property
    def asymmetry(self) -> float:
        """float: Asymmetry of the profile about its chord (section 3.6).

        ``(A_above - A_below) / (A_above + A_below)``, where ``A_above`` and
        ``A_below`` are the areas between profile and chord where the profile
        lies above and below it. Zero for a profile that is odd about the
        middle of its chord; positive when the bed bulges above the chord.
        """
        u, v, _, _ = self._chord_frame()
        above = np.trapezoid(np.clip(v, 0, None), u)
        below = np.trapezoid(np.clip(-v, 0, None), u)
        return float((above - below) / (above + below))

    @property
    def sagitta(self) -> float:
        """float: Largest distance of the profile from its chord, over R."""
        _, v, _, _ = self._chord_frame()
        return float(np.max(np.abs(v)))

    @cached_property
    def dilated_fill(self) -> float:
        """float: Area of the bed below the surface over the drum's area.

        Computed independently of the solver, as the area of the polygon of
        the interpolated profile closed by the drum wall from toe to shoulder.
        """
        x, y, _ = self.sample(20001)
        toe_angle = math.atan2(y[0], x[0])
        if toe_angle > self.shoulder_angle:
            toe_angle -= 2 * math.pi
        arc = np.linspace(toe_angle, self.shoulder_angle, 20001)
        px = np.concatenate([np.cos(arc), x[::-1][1:-1]])
        py = np.concatenate([np.sin(arc), y[::-1][1:-1]])
        area = 0.5 * np.sum(px * np.roll(py, -1) - np.roll(px, -1) * py)
        return float(area / math.pi)

    def summary(self) -> dict:
        """The profile's landmarks as a JSON-ready dict (normalised by R).

        Returns:
            dict: toe, shoulder, inflection, max_slope, max_slope_at,
            dilated_fill, asymmetry, inflection_offset, K, model, reading, ...
        """
        return {
            "model": self.model,
            "reading": self.reading,
            "radius_m": self.radius,
            "mean_friction": self.mean_friction,
            "K": self.K,
            "toe": list(self.toe),
            "shoulder": list(self.shoulder),
            "inflection": list(self.inflection),
            "max_slope": self.max_slope,
            "max_slope_at": self.max_slope_at,
            "dilated_fill": self.dilated_fill,
            "asymmetry": self.asymmetry,
            "inflection_offset": self.inflection_offset,
        }


class FreeSurfaceModel:
    """Base class of the free-surface models: builds ``K`` and solves for profiles.

    Args:
        drum: The drum.
        operation: Rotation rate and fill.
        material: The bulk material.
        reading: How the rotation rate enters ``K``; a key of
            :data:`ROTATION_READINGS`.
    """

    name: str = ""
    flux_exponent: int = 0
    """Power ``p`` of the flux coefficient in the slope equation."""
    depth_exponent: float = 0
    """Power of the flowing-layer depth in ``K`` (for the infeasibility advice)."""

    def __init__(
        self, drum: Drum, operation: Operation, material: Material, reading: str = "as-printed"
    ):
        if reading not in ROTATION_READINGS:
            raise ParameterError(
                "surface.reading", reading, f"one of {', '.join(ROTATION_READINGS)}"
            )
        self.drum = drum
        self.operation = operation
        self.material = material
        self.reading = reading

    @property
    def rotation_rate_in_K(self) -> float:
        """float: The number that stands for omega in ``K`` under the reading."""
        if self.reading == "omega-rev-per-s":
            return self.operation.rev_per_s
        return self.operation.rotation_rate

    @property
    def K(self) -> float:  # pragma: no cover - abstract
        """float: The dimensionless flux coefficient."""
        raise NotImplementedError

    def solve(
        self, mean_friction: float, fill: float | None = None, *, rtol: float = 1e-10,
        explain: bool = True,
    ) -> FreeSurfaceProfile:
        """Solve the free surface for a mean friction.

        The shoulder is found with the adaptive integrator alone; the returned
        profile is integrated once more with nodes no farther apart than
        ``node_spacing(rtol)``, so that the cubic Hermite interpolation between
        nodes is as accurate as the integration.

        Args:
            mean_friction: Mean friction ``mu`` of the mixture (eq. 3.14).
            fill: Dilated filling fraction; defaults to ``operation.fill``.
            rtol: Tolerance of the adaptive integrator, of the fill and of the
                interpolated profile.
            explain: If a surface does not exist, compute the critical ``K`` for
                the error message (about 0.1 s); ``False`` raises at once.

        Returns:
            FreeSurfaceProfile: The profile.

        Raises:
            InfeasibleSurfaceError: If no steady surface holds the bed.
        """
        fill = self.operation.fill if fill is None else fill
        mu, fill, rtol = _check_solve_inputs(mean_friction, fill, rtol)
        angle = _find_shoulder(mu, self.K, self.flux_exponent, fill, rtol)
        if angle is None:
            K_critical = self.critical_K(mu, fill) if explain else math.nan
            raise InfeasibleSurfaceError(
                self.name, self.K, K_critical, self.depth_exponent, self.reading
            )
        max_step = node_spacing(rtol)
        capacity = int(8 / max_step) + 1000
        xs, ys, ss = np.empty(capacity), np.empty(capacity), np.empty(capacity)
        status, n, _, _ = _integrate_profile(
            angle, mu, self.K, self.flux_exponent, rtol, max_step, xs, ys, ss
        )
        if status != _OK or n >= capacity:  # pragma: no cover - guarded by _find_shoulder
            raise RuntimeError(f"free-surface integration failed with status {status}")
        # nodes run from shoulder to toe; store them by increasing x
        return FreeSurfaceProfile(
            model=self.name,
            reading=self.reading,
            radius=self.drum.radius,
            mean_friction=mu,
            K=self.K,
            fill=fill,
            shoulder_angle=angle,
            nodes_x=xs[:n][::-1].copy(),
            nodes_y=ys[:n][::-1].copy(),
            nodes_slope=ss[:n][::-1].copy(),
            rtol=rtol,
        )

    def critical_K(self, mean_friction: float, fill: float | None = None) -> float:
        """The smallest ``K`` for which a surface with this fill exists.

        Args:
            mean_friction: Mean friction ``mu``.
            fill: Dilated filling fraction; defaults to ``operation.fill``.

        Returns:
            float: The critical ``K`` (relative accuracy about 1e-6).
        """
        fill = self.operation.fill if fill is None else fill
        mu, fill, _ = _check_solve_inputs(mean_friction, fill, 1e-8)
        return critical_K(mu, fill, self.flux_exponent)


def _check_solve_inputs(mean_friction, fill, rtol):
    mu = float(mean_friction)
    if not (math.isfinite(mu) and 0 < mu <= 10):
        raise ParameterError("mean_friction", mean_friction, "a number in (0, 10]")
    fill = float(fill)
    if not (0 < fill < 1):
        raise ParameterError("operation.fill", fill, "a number in (0, 1)")
    rtol = float(rtol)
    if not (1e-14 <= rtol <= 1e-2):
        raise ParameterError("surface.rtol", rtol, "a number in [1e-14, 1e-2]")
    return mu, fill, rtol


def node_spacing(rtol: float) -> float:
    """Largest node spacing (normalised x) for a profile of tolerance ``rtol``.

    The error of cubic Hermite interpolation scales as the fourth power of the
    spacing; ``0.3 rtol^(1/4)`` (at most 0.05) keeps it below ``rtol``.

    Args:
        rtol: The profile's tolerance.

    Returns:
        float: The spacing.
    """
    return min(0.05, 0.3 * rtol**0.25)


SEARCH_STEP = 0.1
"""Largest step of the integrations that search for the shoulder."""


def _find_shoulder(
    friction: float, K: float, exponent: int, fill: float, rtol: float
) -> float | None:
    """Shoulder angle whose profile encloses ``fill * pi``; None if infeasible.

    Profiles from higher shoulders lie above lower ones, so the bed area grows
    with the shoulder angle. Profiles that break down (no real slope) count as
    "too high". A coarse scan finds where the predicate "too high" switches on;
    bisection and Brent's method then pin the root.
    """
    empty = np.empty(0)
    target = fill * math.pi

    def excess(angle: float) -> float:
        status, _, line_area, toe_angle = _integrate_profile(
            angle, friction, K, exponent, rtol, SEARCH_STEP, empty, empty, empty
        )
        if status != _OK:
            return math.inf
        return _bed_area(line_area, angle, toe_angle) - target

    # the surface leaves the shoulder with slope mu; it enters the drum only for
    # angles in (atan(mu) - pi/2, atan(mu) + pi/2)
    low = math.atan(friction) - math.pi / 2
    angles = np.linspace(low, low + math.pi, 65)[1:-1]
    values = [excess(a) for a in angles]
    for i in range(len(angles) - 1):
        if not (values[i] <= 0 < values[i + 1]):
            continue
        a, b = angles[i], angles[i + 1]
        if math.isinf(values[i + 1]):
            # bisect for the root or for the edge of breakdown
            for _ in range(80):
                mid = 0.5 * (a + b)
                if excess(mid) <= 0:
                    a = mid
                else:
                    b = mid
                if b - a < 1e-15:
                    break
            if math.isinf(excess(b)):
                if abs(excess(a)) <= rtol * target:
                    return a
                continue
        return brentq(excess, a, b, xtol=1e-15, rtol=1e-15)
    return None


def critical_K(mean_friction: float, fill: float, exponent: int) -> float:
    """Smallest flux coefficient ``K`` for which a surface with this fill exists.

    A larger ``K`` lowers the flux term everywhere, so feasibility is monotone
    in ``K`` and bisection on ``log K`` finds the threshold.

    Args:
        mean_friction: Mean friction ``mu``.
        fill: Dilated filling fraction.
        exponent: Flux exponent ``p`` of the model (2 Bagnold, 1 Newton).

    Returns:
        float: The critical ``K``.
    """

    def feasible(K):
        return _find_shoulder(mean_friction, K, exponent, fill, 1e-9) is not None

    low, high = 1e-3, 1.0
    while not feasible(high):
        low, high = high, high * 4
        if high > 1e12:  # pragma: no cover - every fill in (0, 1) is feasible eventually
            raise RuntimeError("no feasible K found")
    while feasible(low):
        high, low = low, low / 4
        if low < 1e-12:
            return 0.0
    while high / low > 1 + 1e-7:
        mid = math.sqrt(low * high)
        if feasible(mid):
            high = mid
        else:
            low = mid
    return high


class BagnoldSurface(FreeSurfaceModel):
    """Bagnoldian free surface (eqs. 3.4, 3.5).

    The collisional (Bagnold) stress ``A (dv/dx)^2`` in the flowing layer gives
    a layer flux proportional to ``[cos(theta)(tan(theta) - mu)]^(1/2)``, hence
    ``K_B [(y' - mu)/sqrt(1 + y'^2)]^(1/2) = 1 - x^2 - y^2`` with
    ``K_B = 4 sqrt(phi g x0^5) / (5 lambda omega d R^2)``.
    """

    name = "bagnold"
    flux_exponent = 2
    depth_exponent = 2.5

    @property
    def K(self) -> float:
        """float: ``K_B`` of eq. 3.5 (with omega as the reading says)."""
        m = self.material
        depth = m.resolved_flowing_layer_depth(self.drum)
        return (
            4 * math.sqrt(m.solid_fraction * STANDARD_GRAVITY * depth**5)
            / (5 * m.resolved_linear_concentration * self.rotation_rate_in_K
               * m.grain_size * self.drum.radius**2)
        )


class NewtonSurface(FreeSurfaceModel):
    """Newtonian free surface (eqs. 3.6, 3.7).

    A constant viscosity ``eta`` in the flowing layer gives
    ``K_N (y' - mu)/sqrt(1 + y'^2) = 1 - x^2 - y^2`` with
    ``K_N = 2 phi g rho_m x0^3 / (3 eta omega R^2)``.
    """

    name = "newton"
    flux_exponent = 1
    depth_exponent = 3.0

    @property
    def K(self) -> float:
        """float: ``K_N`` of eq. 3.7 (with omega as the reading says)."""
        m = self.material
        depth = m.resolved_flowing_layer_depth(self.drum)
        return (
            2 * m.solid_fraction * STANDARD_GRAVITY * m.grain_density * depth**3
            / (3 * m.viscosity * self.rotation_rate_in_K * self.drum.radius**2)
        )


SURFACE_MODELS = {"bagnold": BagnoldSurface, "newton": NewtonSurface}
"""dict: The free-surface models by name."""


def make_surface_model(
    name: str, drum: Drum, operation: Operation, material: Material, reading: str = "as-printed"
) -> FreeSurfaceModel:
    """Free-surface model chosen by name.

    Args:
        name: ``"bagnold"`` or ``"newton"``.
        drum: The drum.
        operation: Rotation rate and fill.
        material: The bulk material.
        reading: Rotation reading, a key of :data:`ROTATION_READINGS`.

    Returns:
        FreeSurfaceModel: The model.
    """
    try:
        cls = SURFACE_MODELS[name]
    except KeyError:
        raise ParameterError("surface.model", name, f"one of {', '.join(SURFACE_MODELS)}") from None
    return cls(drum, operation, material, reading)
