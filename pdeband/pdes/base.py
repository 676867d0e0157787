"""The n-species axial segregation PDE as a py-pde class.

:class:`SegregationPDE` evolves the concentrations ``C_1 .. C_{n-1}`` of an
n-species mixture along the drum axis ``z`` in ``[0, W]`` with no-flux end
walls (``C_n = 1 - sum``). Every model is a list of flux terms
(:class:`~pdeband.pdes.kernels.FluxTerm`) held symbolically: the continuum
equations that :attr:`SegregationPDE.expressions` prints and the compiled
finite-volume kernel are both generated from that one list.

Models (``model=``):

* ``"regularized"`` (default): the mean-friction gradient flow of DESIGN.md
  section 3, ``dC_i/dt = d/dz[ D_F dC_i/dz - C_i (mu_i - mubar) d/dz(K mubar +
  kappa d2 mubar/dz2) ]``, the gradient flow of
  ``F = int D_F sum C ln C - K mubar^2/2 + kappa/2 (d mubar/dz)^2`` with the
  mobility ``C_i (delta_ij - C_j)``. Well-posed: ``kappa`` sets a band
  wavelength, the entropy keeps every ``C_i`` in (0, 1).
* ``"thesis-first-order"``: eq. 4.12 for two species and eqs. 4.28 to 4.30 /
  section 4.3.3 for n species, ``dC_i/dt = -d/dz[ K C_i (mu_i - mubar)
  (mu_i - mu_n) dC_i/dz ]`` (for two species ``D = -K (mu_1 - mu_2)^2``).
  Backward diffusion where it segregates: ill-posed, its band count depends on
  the grid (``grid_dependent`` is True).
* ``"thesis-second-order"``: eq. A.38 for two species,
  ``dC/dt = d/dz[ D(g) C (1 - C) g ]``, ``g = dC/dz``, with ``D(g)`` from a
  table of :mod:`pdeband.coefficient`. Also grid dependent.

.. autosummary::
   :nosignatures:

   SegregationPDE
   MODELS
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba as nb
import numpy as np
import sympy as sp
from pde import FieldCollection, PDEBase, ScalarField

from ..coefficient import CoefficientTable
from ..errors import ParameterError
from .kernels import (
    D_F,
    D_OF_G,
    K_OF_C,
    KAPPA,
    FluxTerm,
    K,
    face_composition_symbols,
    face_gradient_symbols,
    friction_symbols,
    jacobian_bandwidth,
    kernel_source,
    load_kernel,
)

MODELS = {
    "regularized": "well-posed mean-friction gradient flow with self-diffusion and stiffness",
    "thesis-first-order": "eq. 4.12 / eqs. 4.28-4.30 as printed (ill-posed for D < 0)",
    "thesis-second-order": "eq. A.38 with a gradient-dependent D(g) table (two species)",
}
"""dict: The segregation models by name."""

FACE_MOBILITIES = ("harmonic", "arithmetic")

DEFAULT_INTERFACE_LENGTH = 0.005
"""Interface length ``l`` in m when neither ``stiffness`` nor ``interface_length`` is given."""

DEFAULT_SELF_DIFFUSIVITY_FRACTION = 0.1
"""Default ``D_F`` as a fraction of ``K dmu^2`` (bands coarsen; with 0 they freeze)."""


def _model_terms(model: str, n: int, composition: bool) -> list[FluxTerm]:
    """The flux terms of a model for ``n`` species."""
    c = face_composition_symbols(n)
    mu = friction_symbols(n)
    mubar = sp.Symbol("mubar")
    strength = K_OF_C(c[0]) if composition else K
    terms = []
    for i in range(n - 1):
        drift = c[i] * (mu[i] - mubar)
        if model == "regularized":
            terms += [
                FluxTerm(i, D_F, f"C{i}"),
                FluxTerm(i, -strength * drift, "mubar"),
                FluxTerm(i, -KAPPA * drift, "lap_mubar"),
            ]
        elif model == "thesis-first-order":
            terms.append(FluxTerm(i, -strength * drift * (mu[i] - mu[n - 1]), f"C{i}"))
        else:  # thesis-second-order, two species
            g = face_gradient_symbols(n)
            terms.append(FluxTerm(i, D_OF_G(g[0]) * c[0] * c[1], f"C{i}"))
    return terms


class SegregationPDE(PDEBase):
    """Axial segregation of an n-species granular mixture in a rotating drum.

    Args:
        frictions: Friction coefficients ``mu_1 .. mu_n`` of the species.
        segregation_strength: ``K`` in m^2/s (> 0 segregates); for two species
            ``K = -D / (mu_1 - mu_2)^2`` with ``D`` of the thesis.
        model: A key of :data:`MODELS`.
        self_diffusivity: Axial self-diffusivity ``D_F`` in m^2/s of the
            regularized model; ``None`` takes ``0.1 K dmu^2`` (``dmu`` the
            largest friction contrast): bands then coarsen, with ``D_F = 0``
            they freeze.
        stiffness: Interface stiffness ``kappa`` in m^4/s of the regularized
            model; ``None`` takes ``|K| interface_length^2``.
        interface_length: Interface length ``l`` in m (of the order of the
            grain size), used when ``stiffness`` is None.
        names: Species names (default ``C_1 .. C_n``).
        composition_table: Optional ``D(C)`` table (two species, ``C`` of the
            first species) from :meth:`SegregationCoefficient.composition_table
            <pdeband.coefficient.SegregationCoefficient.composition_table>`;
            replaces the constant ``K`` by ``K(C) = -D(C)/(mu_1 - mu_2)^2``.
        gradient_table: ``D(g)`` table for ``"thesis-second-order"``.
        face_mobility: ``"harmonic"`` (default; keeps ``C`` in [0, 1]) or
            ``"arithmetic"`` face composition.
    """

    explicit_time_dependence = False
    check_implementation = False

    def __init__(
        self,
        frictions: Sequence[float],
        *,
        segregation_strength: float,
        model: str = "regularized",
        self_diffusivity: float | None = None,
        stiffness: float | None = None,
        interface_length: float = DEFAULT_INTERFACE_LENGTH,
        names: Sequence[str] | None = None,
        composition_table: CoefficientTable | None = None,
        gradient_table: CoefficientTable | None = None,
        face_mobility: str = "harmonic",
    ):
        super().__init__()
        frictions = tuple(float(m) for m in frictions)
        n = len(frictions)
        if n < 2:
            raise ParameterError("frictions", frictions, "at least two species")
        for i, mu in enumerate(frictions):
            if not (math.isfinite(mu) and mu > 0):
                raise ParameterError(f"frictions[{i}]", mu, "a finite number > 0")
        if model not in MODELS:
            raise ParameterError("model", model, f"one of {', '.join(MODELS)}")
        if face_mobility not in FACE_MOBILITIES:
            raise ParameterError("face_mobility", face_mobility, "harmonic or arithmetic")
        K_value = float(segregation_strength)
        if not math.isfinite(K_value):
            raise ParameterError("segregation_strength", segregation_strength, "a finite number")
        names = tuple(names) if names is not None else tuple(f"C_{i + 1}" for i in range(n))
        if len(names) != n or len(set(names)) != n:
            raise ParameterError("names", names, f"{n} distinct names")
        contrast = max(frictions) - min(frictions)
        if model == "regularized":
            if self_diffusivity is None:
                self_diffusivity = DEFAULT_SELF_DIFFUSIVITY_FRACTION * abs(K_value) * contrast**2
            if stiffness is None:
                if not (math.isfinite(interface_length) and interface_length > 0):
                    raise ParameterError("interface_length", interface_length, "a number > 0 in m")
                stiffness = abs(K_value) * interface_length**2
        else:
            self_diffusivity = 0.0 if self_diffusivity is None else self_diffusivity
            stiffness = 0.0 if stiffness is None else stiffness
            if self_diffusivity != 0 or stiffness != 0:
                raise ParameterError(
                    "self_diffusivity", (self_diffusivity, stiffness),
                    f"none for model '{model}' (self-diffusion and stiffness belong to the "
                    "regularized model)",
                )
        for name, value in (("self_diffusivity", self_diffusivity), ("stiffness", stiffness)):
            if not (math.isfinite(value) and value >= 0):
                raise ParameterError(name, value, "a finite number >= 0")
        if model == "thesis-second-order":
            if n != 2:
                raise ParameterError("frictions", frictions, "two species for thesis-second-order")
            if gradient_table is None or gradient_table.variable != "gradient":
                raise ParameterError(
                    "gradient_table", gradient_table,
                    "a D(g) CoefficientTable (SegregationCoefficient.gradient_table)",
                )
        if composition_table is not None:
            if n != 2 or model == "thesis-second-order":
                allowed = "two species with a first-order or regularized model"
                raise ParameterError("composition_table", "given", allowed)
            if composition_table.variable != "concentration":
                variable = composition_table.variable
                raise ParameterError("composition_table", variable, "a D(C) table")
        self.frictions = frictions
        self.names = names
        self.model = model
        self.segregation_strength = K_value
        self.self_diffusivity = float(self_diffusivity)
        self.stiffness = float(stiffness)
        self.face_mobility = face_mobility
        self.composition_table = composition_table
        self.gradient_table = gradient_table
        self.terms = _model_terms(model, n, composition_table is not None)
        self.diagnostics = {}

    # ------------------------------------------------------------------ properties
    @property
    def species_count(self) -> int:
        """int: Number of species ``n``."""
        return len(self.frictions)

    @property
    def grid_dependent(self) -> bool:
        """bool: Whether results depend on the grid (the ill-posed thesis models)."""
        return self.model != "regularized"

    @property
    def jacobian_bandwidth(self) -> int:
        """int: Lower (= upper) bandwidth of the Jacobian for unknowns ordered cell by cell."""
        return jacobian_bandwidth(self.species_count, self.terms)

    @property
    def friction_contrast(self) -> float:
        """float: Largest friction difference ``dmu``."""
        return max(self.frictions) - min(self.frictions)

    # ------------------------------------------------------------------ symbolic form
    def _symbols(self):
        z = sp.Symbol("z")
        n = self.species_count
        fields = [sp.Function(name)(z) for name in self.names]
        mu = sp.symbols(" ".join(f"mu_{name}" for name in self.names))
        if n == 1:  # pragma: no cover
            mu = (mu,)
        return z, fields, mu

    def symbolic_rhs(self, expand: bool = False) -> dict[str, sp.Expr]:
        """The continuum right-hand sides, built from the flux terms.

        Args:
            expand: Replace the mean friction and the last species by their
                definitions (``mubar = sum C_j mu_j``, ``C_n = 1 - sum``) and
                evaluate the derivatives, for numerical comparison.

        Returns:
            dict: Field name -> sympy expression of ``dC/dt``.
        """
        z, fields, mu = self._symbols()
        n = self.species_count
        c = face_composition_symbols(n)
        g = face_gradient_symbols(n)
        mu_face = friction_symbols(n)
        mubar = sp.Function("mubar")(z)
        last = 1 - sum(fields[:-1])
        mean = sum(f * m for f, m in zip(fields[:-1], mu[:-1], strict=True)) + last * mu[-1]
        substitution = {c[i]: fields[i] for i in range(n)}
        substitution.update({mu_face[i]: mu[i] for i in range(n)})
        substitution.update({g[i]: sp.Derivative(fields[i], z) for i in range(n - 1)})
        substitution[sp.Symbol("mubar")] = mubar
        potentials = {"mubar": mubar, "lap_mubar": sp.Derivative(mubar, (z, 2))}
        potentials.update({f"C{i}": fields[i] for i in range(n - 1)})
        result = {}
        for i in range(n - 1):
            flux = sum(
                (t.mobility.subs(substitution) * sp.Derivative(potentials[t.potential], z)
                 for t in self.terms if t.species == i),
                sp.Integer(0),
            )
            rate = sp.Derivative(flux, z)
            if expand:
                rate = rate.subs({mubar: mean, fields[-1]: last}).doit()
            result[self.names[i]] = rate
        return result

    @property
    def expressions(self) -> dict[str, str]:
        """dict: ``dC/dt`` of each evolved species as text (``mubar`` = mean friction)."""
        return {name: str(expr) for name, expr in self.symbolic_rhs().items()}

    @property
    def latex(self) -> dict[str, str]:
        """dict: ``dC/dt`` of each evolved species in LaTeX."""
        return {
            name: sp.latex(expr).replace(r"\operatorname{mubar}", r"\bar{\mu}")
            for name, expr in self.symbolic_rhs().items()
        }

    def __repr__(self) -> str:
        return (
            f"{self.__class__.__name__}(frictions={self.frictions}, model={self.model!r}, "
            f"segregation_strength={self.segregation_strength:.4g}, "
            f"self_diffusivity={self.self_diffusivity:.4g}, stiffness={self.stiffness:.4g})"
        )

    # ------------------------------------------------------------------ numerics
    def kernel_source(self) -> str:
        """Source of this model's generated finite-volume kernel.

        Returns:
            str: Python source (see :mod:`pdeband.pdes.kernels`).
        """
        return kernel_source(self.species_count, self.terms, self.face_mobility)

    def _kernel_arguments(self):
        table = self.gradient_table or self.composition_table
        if self.composition_table is not None:
            contrast = self.frictions[0] - self.frictions[1]
            strength = -self.composition_table.values / contrast**2
            table = CoefficientTable(
                "concentration", self.composition_table.nodes, strength, "identity", 1.0
            )
        if table is None:
            nodes, coefficients, scale = np.zeros(2), np.zeros((4, 1)), 1.0
        else:
            nodes, coefficients, scale = table.nodes, table.coefficients, table.scale
        parameters = np.array(
            [self.segregation_strength, self.self_diffusivity, self.stiffness, scale]
        )
        return (
            np.array(self.frictions), parameters, np.ascontiguousarray(nodes),
            np.ascontiguousarray(coefficients),
        )

    def _grid_spacing(self, state) -> float:
        grid = state.grid
        if grid.num_axes != 1 or grid.periodic[0]:
            raise ParameterError(
                "grid", grid, "a 1-D non-periodic CartesianGrid along the drum axis"
            )
        return float(grid.discretization[0])

    def _check_state(self, state) -> None:
        expected = self.species_count - 1
        count = len(state) if isinstance(state, FieldCollection) else 1
        if expected == 1 and not isinstance(state, ScalarField):
            raise ParameterError("state", type(state).__name__, "a ScalarField for two species")
        if count != expected:
            raise ParameterError("state", f"{count} fields", f"{expected} fields (n - 1 species)")

    def evolution_rate(self, state, t: float = 0):
        """Evaluate ``dC/dt`` (numpy interface, same compiled kernel).

        Args:
            state: ScalarField (two species) or FieldCollection (n - 1 fields).
            t: Time (unused: the models are autonomous).

        Returns:
            The rate as a field of the same kind.
        """
        self._check_state(state)
        dz = self._grid_spacing(state)
        kernel = load_kernel(self.kernel_source())
        data = np.ascontiguousarray(state.data, dtype=float)
        c = data.reshape(self.species_count - 1, -1)
        out = np.empty_like(c)
        kernel(c, *self._kernel_arguments(), dz, out)
        rate = state.copy()
        rate.data[...] = out.reshape(data.shape)
        return rate

    def make_evolution_rate(self, state, backend=None):
        """Compiled ``dC/dt`` for py-pde's solvers.

        Args:
            state: Example state (for the grid and the shape).
            backend: The py-pde backend (numba or numpy; both use the kernel).

        Returns:
            callable: ``rate(state_data, t)``.
        """
        self._check_state(state)
        dz = self._grid_spacing(state)
        kernel = load_kernel(self.kernel_source())
        mu, parameters, nodes, coefficients = self._kernel_arguments()
        fields = self.species_count - 1

        @nb.njit
        def rate(state_data, t):
            c = np.ascontiguousarray(state_data).reshape((fields, -1))
            out = np.empty_like(c)
            kernel(c, mu, parameters, nodes, coefficients, dz, out)
            return out.reshape(state_data.shape)

        return rate

    def make_jacobian(self, state, band: int | None = None):
        """The exact Jacobian of the rate, for unknowns ordered cell by cell.

        The unknowns are ``y[j (n - 1) + i] = C_i(j)`` (all species of cell 0,
        then cell 1, ...), and the Jacobian ``J[r, q] = d rate_r / d y_q`` is
        returned in LAPACK's packed banded form with ``lband = uband = band``,
        ``packed[band + r - q, q] = J[r, q]`` (what scipy's LSODA expects with
        ``lband``/``uband``). It is compiled with the kernel (same generated
        module, cached on disk the same way).

        Args:
            state: Example state (for the grid and the number of fields).
            band: Bandwidth of the packed array; at least (and by default)
                :attr:`jacobian_bandwidth`.

        Returns:
            callable: ``jac(y, t) -> packed`` with ``packed`` of shape
            ``(2 band + 1, y.size)``.
        """
        self._check_state(state)
        dz = self._grid_spacing(state)
        minimum = self.jacobian_bandwidth
        band = minimum if band is None else int(band)
        if band < minimum:
            raise ParameterError("band", band, f"at least {minimum} for this model")
        kernel = load_kernel(self.kernel_source(), "jacobian")
        mu, parameters, nodes, coefficients = self._kernel_arguments()
        fields = self.species_count - 1

        def jac(y, t=0.0):
            y = np.asarray(y, dtype=float)
            c = np.ascontiguousarray(y.reshape(-1, fields).T)
            out = np.empty((2 * band + 1, y.size))
            kernel(c, mu, parameters, nodes, coefficients, dz, band, out)
            return out

        return jac

    def make_python_rate(self, state):
        """``dC/dt`` on the solver's cell-major vector, called from Python.

        The cached kernel is called directly, so nothing is compiled per solve
        (py-pde's own solvers need :meth:`make_evolution_rate`, a jitted closure
        compiled at each solve).

        Args:
            state: Example state.

        Returns:
            callable: ``rate(y, t) -> dy/dt`` for ``y[j (n - 1) + i] = C_i(j)``.
        """
        self._check_state(state)
        dz = self._grid_spacing(state)
        kernel = load_kernel(self.kernel_source())
        mu, parameters, nodes, coefficients = self._kernel_arguments()
        fields = self.species_count - 1

        def rate(y, t=0.0):
            c = np.ascontiguousarray(np.asarray(y, dtype=float).reshape(-1, fields).T)
            out = np.empty_like(c)
            kernel(c, mu, parameters, nodes, coefficients, dz, out)
            return out.T.ravel()

        return rate

    def make_post_step_hook(self, state, backend="numpy"):
        """A hook recording the smallest and largest concentration of any species.

        The thesis models can leave [0, 1]; the hook's data
        ``[min, max]`` (in ``solver.info["post_step_data"]``) reports it, and
        :meth:`bounds_report` turns it into a message.

        Args:
            state: Example state.
            backend: The py-pde backend.

        Returns:
            tuple: The hook and its initial data.
        """
        fields = self.species_count - 1

        @nb.njit
        def post_step_hook(state_data, t, post_step_data):
            c = np.ascontiguousarray(state_data).reshape((fields, -1))
            low, high = post_step_data[0], post_step_data[1]
            for j in range(c.shape[1]):
                rest = 1.0
                for i in range(fields):
                    value = c[i, j]
                    rest -= value
                    low = min(low, value)
                    high = max(high, value)
                low = min(low, rest)
                high = max(high, rest)
            post_step_data[0] = low
            post_step_data[1] = high
            return state_data, post_step_data

        return post_step_hook, np.array([np.inf, -np.inf])


def concentration_bounds(pde: SegregationPDE, state) -> tuple[float, float]:
    """Smallest and largest concentration of any species (including ``C_n``).

    Args:
        pde: The PDE (for the number of species).
        state: Its state.

    Returns:
        tuple: ``(min, max)``.
    """
    c = np.asarray(state.data, dtype=float).reshape(pde.species_count - 1, -1)
    full = np.vstack([c, 1 - c.sum(axis=0)])
    return float(full.min()), float(full.max())
