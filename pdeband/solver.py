"""A stiff solver for the segregation PDEs, as a py-pde solver class.

The interface term of the regularized model makes explicit steps scale like
``dz^4`` (about 0.015 s at 512 cells, DESIGN.md section 4), and py-pde's own
implicit solvers use fixed-point iterations that fail beyond a few explicit
steps. :class:`StiffSolver` integrates the method-of-lines system with
LSODA (variable-order BDF/Adams with automatic stiffness switching) and a
banded Jacobian: the unknowns are ordered cell by cell (all species of cell 0,
then cell 1, ...), so the Jacobian of the five-cell stencil is banded with
``3 (n - 1) - 1`` diagonals on either side. By default the Jacobian is the
exact one compiled with the kernel
(:meth:`~pdeband.pdes.SegregationPDE.make_jacobian`); with
``jacobian="finite-difference"`` LSODA builds it from differences of the
right-hand side (``2 band + 1`` extra evaluations per Jacobian).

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
        jacobian: ``"analytic"`` (default; the exact banded Jacobian of the
            PDE's ``make_jacobian``) or ``"finite-difference"`` (LSODA's own).
            ``info["jacobian"]`` records which one was used.

    ``info`` also holds ``steps``, ``rhs_evaluations`` (including those of
    finite-difference Jacobians) and ``jacobian_evaluations``, summed over
    restarts of the integrator.
    """

    name = "stiff"
    jacobians = ("analytic", "finite-difference")

    def __init__(
        self,
        pde,
        *,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_step: float = math.inf,
        continuous: bool = True,
        backend: str = "numba",
        jacobian: str = "analytic",
    ):
        super().__init__(pde, backend=backend)
        for name, value in (("solver.rtol", rtol), ("solver.atol", atol)):
            if not (math.isfinite(value) and 0 < value < 1):
                raise ParameterError(name, value, "a number in (0, 1)")
        if not max_step > 0:
            raise ParameterError("solver.max_step", max_step, "a number > 0 in s")
        if jacobian not in self.jacobians:
            raise ParameterError("solver.jacobian", jacobian, "analytic or finite-difference")
        if jacobian == "analytic" and not hasattr(pde, "make_jacobian"):
            raise ParameterError("solver.jacobian", jacobian, "finite-difference for this PDE")
        self.jacobian = jacobian
        self.rtol = rtol
        self.atol = atol
        self.max_step = max_step
        self.continuous = continuous

    def _bandwidth(self, fields: int) -> int:
        bandwidth = getattr(self.pde, "jacobian_bandwidth", None)
        if bandwidth is not None:
            return bandwidth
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
        shape = state.data.shape
        fields = 1 if len(shape) == 1 else shape[0]
        cells = shape[-1]
        band = self._bandwidth(fields)
        self.info.update(
            {"dt": dt, "steps": 0, "stochastic": False, "method": "LSODA", "band": band,
             "rtol": self.rtol, "atol": self.atol, "jacobian": self.jacobian,
             "jacobian_evaluations": 0, "rhs_evaluations": 0}
        )
        if self.jacobian == "analytic":
            packed = self.pde.make_jacobian(state, band)

            def jac(t, y):
                return packed(y, t)
        else:
            jac = None
        if hasattr(self.pde, "make_python_rate"):
            # record the concentration extremes in numpy (no per-solve compilation)
            def hook(data, t, bounds):
                c = np.reshape(data, (fields, cells))
                rest = 1 - c.sum(axis=0)
                bounds[0] = min(bounds[0], c.min(), rest.min())
                bounds[1] = max(bounds[1], c.max(), rest.max())
                return data, bounds

            self.info["post_step_data"] = np.array([np.inf, -np.inf])
        else:
            hook, self.info["post_step_data"] = self.pde.make_post_step_hook(state)

        def to_state(y):  # cell-major -> field-major
            return np.ascontiguousarray(y.reshape(cells, fields).T).reshape(shape)

        def to_vector(data):
            return np.ascontiguousarray(np.reshape(data, (fields, cells)).T).ravel()

        if hasattr(self.pde, "make_python_rate"):
            # the cached kernel, called from Python: nothing compiles per solve
            vector_rate = self.pde.make_python_rate(state)
            self.info["backend"] = "pdeband kernel"
        else:  # any other py-pde PDE: its backend's compiled right-hand side
            self._select_backend(state)
            rhs = self.backend.make_pde_rhs(self.pde, state)

            def vector_rate(y, t):
                return to_vector(rhs(to_state(y), t))

        def fun(t, y):
            value = vector_rate(y, t)
            if not np.all(np.isfinite(value)):
                raise NonFiniteStateError(f"non-finite evolution rate at t = {t:.6g} s")
            return value

        # evaluation counts of the integrators that were replaced by a restart
        integrator: dict = {"solver": None, "t": None, "y": None, "nfev": 0, "njev": 0}

        def extend(solver, t_end: float) -> bool:
            """Move LSODA's stopping time (its tcrit) forward without a restart."""
            try:
                solver._lsoda_solver._integrator.rwork[0] = t_end
            except AttributeError:  # pragma: no cover - other scipy internals
                return False
            solver.t_bound = t_end
            solver.status = "running"
            return True

        def new_solver(t_start, y, t_end, first_step, jacobian):
            solver = LSODA(
                fun, t_start, y, t_bound=t_end, rtol=self.rtol, atol=self.atol,
                jac=jacobian, lband=band, uband=band, max_step=self.max_step,
                first_step=first_step,
            )
            integrator["solver"] = solver
            self.info["restarts"] = self.info.get("restarts", 0) + 1
            return solver

        def stepper(field, t_start: float, t_end: float) -> float:
            y_now = to_vector(field.data)
            solver = integrator["solver"]
            fresh = (
                solver is None or not self.continuous
                or abs(integrator["t"] - t_start) > 4 * np.spacing(t_start)
                or not np.array_equal(integrator["y"], y_now)
                or not extend(solver, t_end)
            )
            if fresh:
                # LSODA stops exactly at t_bound (itask 5), so the interrupt needs
                # no interpolation; later interrupts move t_bound forward
                if solver is not None:
                    integrator["nfev"] += solver.nfev
                    integrator["njev"] += solver.njev
                solver = new_solver(t_start, y_now, t_end, None if dt is None
                                    else min(dt, t_end - t_start), jac)
            # if LSODA gives up, restart the segment with a small first step, then
            # once more with its own finite-difference Jacobian
            retries = [((t_end - t_start) * 1e-6, jac), ((t_end - t_start) * 1e-6, None)]
            while solver.status == "running":
                message = solver.step()
                self.info["steps"] += 1
                if solver.status == "failed":
                    if not retries:
                        raise NonFiniteStateError(
                            f"LSODA failed at t = {solver.t:.6g} s: {message}"
                        )
                    integrator["nfev"] += solver.nfev
                    integrator["njev"] += solver.njev
                    first_step, jacobian = retries.pop(0)
                    self.info["retries"] = self.info.get("retries", 0) + 1
                    solver = new_solver(t_start, y_now, t_end, first_step, jacobian)
            y_end = solver.y.copy()
            if not np.all(np.isfinite(y_end)):
                raise NonFiniteStateError(f"non-finite state at t = {t_end:.6g} s")
            field.data[...] = to_state(y_end)
            _, self.info["post_step_data"] = hook(field.data, t_end, self.info["post_step_data"])
            integrator["t"], integrator["y"] = t_end, to_vector(field.data)
            self.info["jacobian_evaluations"] = int(integrator["njev"] + solver.njev)
            self.info["rhs_evaluations"] = int(integrator["nfev"] + solver.nfev)
            # one ulp past the interrupt: py-pde fires a tracker when t > t_next - atol
            # with atol = 1e-8 s, which rounds to nothing beyond t = 2^27 s (1.3e8 s)
            return float(np.nextafter(t_end, math.inf))

        return stepper
