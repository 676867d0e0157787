"""A stiff solver for the segregation PDEs, as a py-pde solver class.

The interface term of the regularized model makes explicit steps scale like
``dz^4`` (about 0.015 s at 512 cells, DESIGN.md section 4), and py-pde's own
implicit solvers use fixed-point iterations that fail beyond a few explicit
steps. :class:`StiffSolver` integrates the method-of-lines system with
LSODA (variable-order BDF/Adams with automatic stiffness switching) and a
banded Jacobian: the unknowns are ordered cell by cell (all species of cell 0,
then cell 1, ...), so the Jacobian of the five-cell stencil is banded with
``3 (n - 1) - 1`` diagonals on either side.

It is registered with py-pde under the name ``"stiff"``, so that
``eq.solve(state, t_range, solver="stiff")``, trackers and storage work
unchanged. One integrator runs across tracker interrupts (LSODA stops exactly at
each interrupt and continues from there), so interrupts do not reset its step
size or order.

.. autosummary::
   :nosignatures:

   StiffSolver
"""

from __future__ import annotations

import math

import numpy as np
from pde.solvers.base import SolverBase
from scipy.integrate import LSODA

from .errors import ParameterError, PdebandError


class NonFiniteStateError(PdebandError, RuntimeError):
    """The integration produced a non-finite value."""


class StiffSolver(SolverBase):
    """LSODA with a banded Jacobian for :class:`~pdeband.pdes.SegregationPDE`.

    Args:
        pde: The segregation PDE.
        rtol: Relative tolerance of the integrator.
        atol: Absolute tolerance (concentrations are of order one).
        max_step: Largest time step in s.
        continuous: Keep one integrator across tracker interrupts (fastest). With
            ``False`` the integrator restarts at every interrupt, so that a run
            stopped at an interrupt and resumed from its state repeats the
            uninterrupted run exactly.
        backend: py-pde backend of the right-hand side (default numba).
    """

    name = "stiff"

    def __init__(
        self,
        pde,
        *,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_step: float = math.inf,
        continuous: bool = True,
        backend: str = "numba",
    ):
        super().__init__(pde, backend=backend)
        for name, value in (("solver.rtol", rtol), ("solver.atol", atol)):
            if not (math.isfinite(value) and 0 < value < 1):
                raise ParameterError(name, value, "a number in (0, 1)")
        if not max_step > 0:
            raise ParameterError("solver.max_step", max_step, "a number > 0 in s")
        self.rtol = rtol
        self.atol = atol
        self.max_step = max_step
        self.continuous = continuous

    def _bandwidth(self, fields: int) -> int:
        radius = 2 if any(t.potential == "lap_mubar" for t in self.pde.terms) else 1
        return (radius + 1) * fields - 1

    def make_stepper(self, state, dt: float | None = None):
        """Create the stepping function (see :class:`pde.solvers.base.SolverBase`).

        Args:
            state: Example state.
            dt: Initial time step (optional).

        Returns:
            callable: ``stepper(state, t_start, t_end) -> t_end``.
        """
        self._select_backend(state)
        rhs = self.backend.make_pde_rhs(self.pde, state)
        shape = state.data.shape
        fields = 1 if len(shape) == 1 else shape[0]
        cells = shape[-1]
        band = self._bandwidth(fields)
        self.info.update(
            {"dt": dt, "steps": 0, "stochastic": False, "method": "LSODA", "band": band,
             "rtol": self.rtol, "atol": self.atol, "jacobian_evaluations": 0}
        )
        hook, self.info["post_step_data"] = self.pde.make_post_step_hook(state)

        def to_state(y):  # cell-major -> field-major
            return np.ascontiguousarray(y.reshape(cells, fields).T).reshape(shape)

        def to_vector(data):
            return np.ascontiguousarray(np.reshape(data, (fields, cells)).T).ravel()

        def fun(t, y):
            value = to_vector(rhs(to_state(y), t))
            if not np.all(np.isfinite(value)):
                raise NonFiniteStateError(f"non-finite evolution rate at t = {t:.6g} s")
            return value

        integrator: dict = {"solver": None, "t": None, "y": None}

        def extend(solver, t_end: float) -> bool:
            """Move LSODA's stopping time (its tcrit) forward without a restart."""
            try:
                solver._lsoda_solver._integrator.rwork[0] = t_end
            except AttributeError:  # pragma: no cover - other scipy internals
                return False
            solver.t_bound = t_end
            solver.status = "running"
            return True

        def stepper(field, t_start: float, t_end: float) -> float:
            y_now = to_vector(field.data)
            solver = integrator["solver"]
            fresh = (
                solver is None or not self.continuous or integrator["t"] != t_start
                or not np.array_equal(integrator["y"], y_now)
                or not extend(solver, t_end)
            )
            if fresh:
                # LSODA stops exactly at t_bound (itask 5), so the interrupt needs
                # no interpolation; later interrupts move t_bound forward
                solver = LSODA(
                    fun, t_start, y_now, t_bound=t_end, rtol=self.rtol, atol=self.atol,
                    lband=band, uband=band, max_step=self.max_step,
                    first_step=None if dt is None else min(dt, t_end - t_start),
                )
                integrator["solver"] = solver
                self.info["restarts"] = self.info.get("restarts", 0) + 1
            while solver.status == "running":
                message = solver.step()
                self.info["steps"] += 1
                if solver.status == "failed":
                    raise NonFiniteStateError(f"LSODA failed at t = {solver.t:.6g} s: {message}")
            y_end = solver.y.copy()
            if not np.all(np.isfinite(y_end)):
                raise NonFiniteStateError(f"non-finite state at t = {t_end:.6g} s")
            field.data[...] = to_state(y_end)
            _, self.info["post_step_data"] = hook(field.data, t_end, self.info["post_step_data"])
            integrator["t"], integrator["y"] = t_end, to_vector(field.data)
            self.info["jacobian_evaluations"] = solver.njev
            return t_end

        return stepper
