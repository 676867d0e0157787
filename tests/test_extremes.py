"""Stability of the regularized model at the extremes of its parameters.

The checks of ``benchmarks/extremes.py`` as tests: every run with pdeband's
stiff solver, guarded by :class:`~pdeband.trackers.BoundsTracker` as
``pdeband run`` guards it, either completes with every concentration in [0, 1]
within 1e-10, every species conserved to 1e-10 relative and no NaN, or stops
with a clear reason (``eq.diagnostics["controller"]["stop_reason"]`` or a
:class:`~pdeband.errors.PdebandError`), keeping a good last state.

The sweep is slow and opt-in (``pytest -m slow``); one representative case
runs by default.
"""

from __future__ import annotations

import math

import numpy as np
import pde
import pytest

from pdeband.bands import full_composition
from pdeband.errors import PdebandError
from pdeband.initial import uniform_with_noise
from pdeband.pdes import SegregationPDE
from pdeband.trackers import BoundsTracker

LENGTH = 0.285
K_BASE = 2.1062e-5
TOLERANCE = 1e-10  # bounds, and conservation relative


def build(contrast=0.1, fraction=0.5, df_factor=None, interface_length=0.005, cells=256,
          species=2):
    """PDE and seeded initial state; ``df_factor`` is D_F over K dmu^2 C0 (1 - C0)."""
    dz = LENGTH / cells
    if species == 2:
        frictions = (0.56 - contrast / 2, 0.56 + contrast / 2)
        fractions = [fraction, 1 - fraction]
        mobility = fraction * (1 - fraction)
    else:
        frictions = tuple(0.56 - contrast / 2 + contrast * i / 3 for i in range(species))
        fractions = [1 / species] * species
        mobility = 0.25
    threshold = K_BASE * contrast**2 * mobility
    eq = SegregationPDE(
        frictions, segregation_strength=K_BASE,
        self_diffusivity=None if df_factor is None else df_factor * threshold,
        interface_length=dz if interface_length is None else interface_length,
    )
    grid = pde.CartesianGrid([[0.0, LENGTH]], cells)
    state = uniform_with_noise(grid, fractions, amplitude=min(1e-3, min(fractions) / 10),
                               correlation_length=0.005, seed=1)
    return eq, state


def check_run(t_end=1e5, **case):
    """Run one case and assert: completes within bounds, or stops with a reason."""
    eq, state = build(**case)
    before = full_composition(np.array(state.data)).sum(axis=1)
    bounds = BoundsTracker(list(np.linspace(t_end / 50, t_end, 50)), tolerance=TOLERANCE,
                           conservation_tolerance=TOLERANCE)
    try:
        result = eq.solve(state, t_range=t_end * (1 + 1e-12), solver="stiff", tracker=[bounds])
    except PdebandError as err:  # the solver met a non-finite state: a clear reason
        assert str(err)
        assert bounds.last_good_state is not None
        assert np.all(np.isfinite(bounds.last_good_state.data))
        return "stopped"
    if bounds.stop_reason is not None:
        reason = eq.diagnostics["controller"]["stop_reason"]
        assert reason == bounds.stop_reason
        assert "left [0, 1]" in reason or "drifted" in reason or "non-finite" in reason
        good = full_composition(np.array(bounds.last_good_state.data))
        assert np.all(np.isfinite(good))
        assert good.min() >= -TOLERANCE and good.max() <= 1 + TOLERANCE
        return "stopped"
    data = np.array(result.data)
    assert np.all(np.isfinite(data))
    full = full_composition(data)
    assert full.min() >= -TOLERANCE and full.max() <= 1 + TOLERANCE
    drift = np.max(np.abs(full.sum(axis=1) - before) / before)
    assert drift <= TOLERANCE
    assert eq.diagnostics["controller"]["stop_reason"] == "Reached final time"
    return "ok"


def test_extreme_mean_concentration_is_stable():
    """Fast representative: C0 = 0.1 segregating (D_F half the threshold), 64 cells."""
    assert check_run(fraction=0.1, df_factor=0.5, cells=64) == "ok"


CASES = {
    "contrast-0.01": {"contrast": 0.01},
    "contrast-0.5": {"contrast": 0.5},
    "C0-0.02": {"fraction": 0.02},
    "C0-0.98": {"fraction": 0.98},
    "C0-0.02-segregating": {"fraction": 0.02, "df_factor": 0.5},
    "C0-0.98-segregating": {"fraction": 0.98, "df_factor": 0.5},
    "D_F-zero": {"df_factor": 0.0},
    "D_F-0.99-threshold": {"df_factor": 0.99},
    "D_F-threshold": {"df_factor": 1.0},
    "D_F-twice-threshold": {"df_factor": 2.0},
    "l-one-cell": {"interface_length": None},
    "l-tenth-of-drum": {"interface_length": LENGTH / 10},
    "cells-64": {"cells": 64},
    "cells-4096": {"cells": 4096},
    "t_end-1e6": {"t_end": 1e6},
    "sharpest": {"contrast": 0.5, "df_factor": 0.0, "interface_length": None, "t_end": 1e6},
    "C0-0.02-D_F-zero": {"fraction": 0.02, "contrast": 0.5, "df_factor": 0.0, "t_end": 1e6},
    "C0-0.98-D_F-zero": {"fraction": 0.98, "contrast": 0.5, "df_factor": 0.0, "t_end": 1e6},
    "cells-4096-D_F-zero-l-one-cell": {"cells": 4096, "df_factor": 0.0,
                                       "interface_length": None},
    "four-species-sharp": {"species": 4, "contrast": 0.15, "df_factor": 0.0,
                           "interface_length": None, "t_end": 1e6},
    "four-species-contrast-0.5": {"species": 4, "contrast": 0.5, "t_end": 1e6},
}


class TestExtremes:
    """The sweep of benchmarks/extremes.py (opt-in: ``pytest -m slow``)."""

    pytestmark = pytest.mark.slow

    @pytest.mark.parametrize("case", list(CASES.values()), ids=list(CASES))
    def test_completes_in_bounds_or_stops_with_a_reason(self, case):
        assert check_run(**case) in ("ok", "stopped")

    @pytest.mark.parametrize("df_factor", [0.5, None])
    def test_well_posed_cases_complete(self, df_factor):
        """With self-diffusion the base case must complete (not merely stop)."""
        assert check_run(df_factor=df_factor) == "ok"

    def test_bounds_tighten_with_the_tolerance(self):
        """D_F = 0: the excursion from [0, 1] is time-integration error."""
        excursions = []
        for rtol, atol in ((1e-6, 1e-9), (1e-8, 1e-12)):
            eq, state = build(contrast=0.5, df_factor=0.0, interface_length=None)
            result = eq.solve(state, t_range=1e5, solver="stiff", tracker=None, rtol=rtol,
                              atol=atol)
            full = full_composition(np.array(result.data))
            assert np.all(np.isfinite(full))
            excursions.append(max(-full.min(), full.max() - 1, 0.0))
        assert excursions[1] < excursions[0] / 10 or excursions[0] <= TOLERANCE
        assert not math.isnan(excursions[1])
