"""
Error against wall time: grid size, tolerance and solver
========================================================

The demo preset (two species, D_F = 0.1 |D|, l = 5 mm) from its seeded noise
to its planned end time (three predicted onset times, about 1.1e5 s: the bands
have saturated), solved

* with pdeband's default stiff solver on 64 .. 1024 cells, each at rtol
  1e-3 .. 1e-9 (atol = rtol / 1000);
* with scipy ``solve_ivp`` (BDF with the banded ``jac_sparsity``; LSODA with
  ``lband = uband = 2``) on a numpy right-hand side of the same scheme, at 256
  cells, the same tolerances;
* with py-pde's explicit Euler at its stable dt on pdeband's kernel, 64 .. 256
  cells (finer grids need dt ~ dz^4: 5e6 steps and more).

Two errors against a 2048-cell reference (pdeband stiff, rtol 1e-10, atol
1e-13):

* the band-count error ``|bands - bands_ref|`` (bands narrower than l / 2 are
  not counted, as in ``pdeband run``);
* the profile L2 error: the RMS over cells of the difference between the
  profile and the reference averaged onto the coarse cells (the finite-volume
  restriction: the seeded noise is the same continuous field on every grid,
  so the 2048-cell cells average exactly to the coarse initial state).

The reference runs (rtol 1e-10) are given a first step ``dt = 1`` s: without
it LSODA at 2048 cells and rtol 1e-10 can stay in its non-stiff (Adams) mode
at the explicit step of about 2e-5 s and never finish (it depends on the end
time: 3e4 s and 1.0932378787e5 s stall, 1.0932e5 s does not). The swept runs use
the solver's defaults.

For the tolerance sweep the time-integration error alone (against the same grid
at rtol 1e-10) is printed too. The figure is written to
``docs/figures/performance_tradeoff.png``. Wall times are of one ``eq.solve``
call each, after a first call that compiled or loaded the kernels; they are
noisy (about +-30 % on a shared 2-core machine).

Run: ``PYTHONPATH=. python3 benchmarks/tradeoff.py`` (``--quick``: 64 .. 256
cells, three tolerances, a 512-cell reference).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from common import (
    REFERENCE_OPTIONS,
    Case,
    band_count,
    euler_stable_dt,
    format_seconds,
    kernel_rate,
    print_table,
    rms,
    run_scipy,
    scene_case,
)

FIRST_STEP = 1.0
"""First step in s of the reference runs (see the module docstring)."""

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "performance_tradeoff.png"


def restrict(fine: np.ndarray, cells: int) -> np.ndarray:
    """Average a fine profile onto ``cells`` coarse cells (the FV restriction)."""
    fine = np.asarray(fine)
    factor = fine.shape[-1] // cells
    return fine.reshape(*fine.shape[:-1], cells, factor).mean(axis=-1)


def solve_stiff(case: Case, **options) -> tuple[np.ndarray, float, float]:
    """Final profile, wall time and steps of one ``eq.solve`` (stiff)."""
    state = case.make_state()
    start = time.perf_counter()
    result = case.eq.solve(state, t_range=case.t_end, solver="stiff", tracker=None, **options)
    wall = time.perf_counter() - start
    return np.array(result.data), wall, case.eq.diagnostics["solver"].get("steps", math.nan)


def solve_euler(case: Case) -> tuple[np.ndarray, float, float]:
    state = case.make_state()
    dt = euler_stable_dt(kernel_rate(case.eq, state), np.ravel(state.data))
    steps = math.ceil(case.t_end / dt)
    dt = case.t_end / steps
    start = time.perf_counter()
    result = case.eq.solve(state, t_range=case.t_end, dt=dt, solver="euler", adaptive=False,
                           tracker=None)
    wall = time.perf_counter() - start
    return np.array(result.data), wall, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    parser.add_argument("--quick", action="store_true", help="fewer grids and tolerances")
    parser.add_argument("--no-figure", action="store_true", help="do not write the figure")
    args = parser.parse_args()
    quick = args.quick
    grids = [64, 128, 256] if quick else [64, 128, 256, 512, 1024]
    tolerances = [1e-3, 1e-6, 1e-9] if quick else [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    reference_cells = 512 if quick else 2048
    explicit_grids = [64, 128] if quick else [64, 128, 256]

    base = scene_case("demo")
    print(f"demo to t_end = {base.t_end:.4g} s; reference {reference_cells} cells, "
          f"rtol {REFERENCE_OPTIONS['rtol']:g}", flush=True)
    ref_case = scene_case("demo", cells=reference_cells)
    ref_case.eq.solve(ref_case.make_state(), t_range=1.0, solver="stiff", tracker=None)
    reference, ref_wall, ref_steps = solve_stiff(ref_case, **REFERENCE_OPTIONS, dt=FIRST_STEP)
    ref_bands = band_count(ref_case, reference)
    print(f"reference: {ref_wall:.2f} s, {ref_steps} steps, {ref_bands} bands", flush=True)

    rows, points = [], []

    def record(solver, cells, rtol, final, wall, steps, same_grid=None):
        case = cases[cells]
        profile_error = rms(final, restrict(reference, cells))
        bands = band_count(case, final)
        time_error = rms(final, same_grid) if same_grid is not None else math.nan
        points.append({"solver": solver, "cells": cells, "rtol": rtol, "wall": wall,
                       "error": profile_error, "band_error": abs(bands - ref_bands),
                       "time_error": time_error})
        rows.append([solver, str(cells), "-" if rtol is None else f"{rtol:.0e}",
                     format_seconds(wall), f"{steps:.0f}", f"{profile_error:.2e}",
                     "-" if math.isnan(time_error) else f"{time_error:.1e}",
                     f"{bands} ({ref_bands})"])
        print("  " + " | ".join(rows[-1]), flush=True)

    cases = {cells: scene_case("demo", cells=cells) for cells in sorted({*grids, 256})}
    same_grid = {}
    for cells in grids:
        case = cases[cells]
        case.eq.solve(case.make_state(), t_range=1.0, solver="stiff", tracker=None)  # compile
        same_grid[cells], _, _ = solve_stiff(case, **REFERENCE_OPTIONS, dt=FIRST_STEP)
        for rtol in tolerances:
            final, wall, steps = solve_stiff(case, rtol=rtol, atol=rtol * 1e-3)
            record("pdeband stiff", cells, rtol, final, wall, steps, same_grid[cells])
    for method in ("BDF", "LSODA"):
        for rtol in tolerances:
            result = run_scipy(cases[256], method, rtol, rtol * 1e-3)
            if result.final is None:
                print(f"  scipy {method} rtol {rtol:g}: {result.note}")
                continue
            record(f"scipy {method} (numpy RHS)", 256, rtol, result.final, result.wall,
                   result.steps, same_grid.get(256))
    for cells in explicit_grids:
        case = cases[cells]
        case.eq.solve(case.make_state(), t_range=1.0, dt=0.01, solver="euler", tracker=None)
        final, wall, steps = solve_euler(case)
        record("py-pde euler + kernel", cells, None, final, wall, steps, same_grid.get(cells))

    print(f"\n## Error against wall time (demo to {base.t_end:.4g} s; reference "
          f"{reference_cells} cells, {ref_bands} bands)\n")
    print_table(["solver", "cells", "rtol", "wall s", "steps", "L2 error (vs ref)",
                 "time error (same grid)", "bands (ref)"], rows)
    recommend(points)
    if not args.no_figure:
        draw(points, reference_cells)


def recommend(points: list[dict]) -> None:
    """The cheapest setting that meets each accuracy goal."""
    print("\n## Cheapest setting per goal (measured)\n")
    goals = [
        ("band count exact", lambda p: p["band_error"] == 0),
        ("band count within one band", lambda p: p["band_error"] <= 1),
        ("profile L2 error < 1e-2", lambda p: p["error"] < 1e-2),
        ("profile L2 error < 1e-3", lambda p: p["error"] < 1e-3),
        ("profile L2 error < 1e-4", lambda p: p["error"] < 1e-4),
    ]
    rows = []

    def describe(p):
        rtol = "-" if p["rtol"] is None else f"{p['rtol']:.0e}"
        return (f"{p['cells']} cells, rtol {rtol}: {format_seconds(p['wall'])} s, "
                f"error {p['error']:.1e}")

    for goal, ok in goals:
        good = [p for p in points if ok(p)]
        ours = [p for p in good if p["solver"] == "pdeband stiff"]
        best = min(good, key=lambda p: p["wall"]) if good else None
        rows.append([goal, describe(min(ours, key=lambda p: p["wall"])) if ours else "none",
                     f"{best['solver']}, {describe(best)}" if best else "none measured"])
    print_table(["goal", "cheapest pdeband stiff", "cheapest of all contenders"], rows)


def draw(points: list[dict], reference_cells: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    stiff = [p for p in points if p["solver"] == "pdeband stiff"]
    colours = plt.cm.viridis(np.linspace(0, 0.9, len({p["cells"] for p in stiff})))
    for colour, cells in zip(colours, sorted({p["cells"] for p in stiff}), strict=True):
        series = sorted((p for p in stiff if p["cells"] == cells), key=lambda p: -p["rtol"])
        walls = [p["wall"] for p in series]
        left.loglog(walls, [max(p["error"], 1e-12) for p in series], "o-", color=colour,
                    label=f"pdeband stiff, {cells} cells (rtol 1e-3 .. 1e-9)")
        right.semilogx(walls, [p["band_error"] for p in series], "o-", color=colour)
    markers = {"scipy BDF (numpy RHS)": "s--", "scipy LSODA (numpy RHS)": "^--",
               "py-pde euler + kernel": "D:"}
    for solver, style in markers.items():
        series = [p for p in points if p["solver"] == solver]
        if not series:
            continue
        label = solver + (", 256 cells" if "scipy" in solver else ", 64 .. 256 cells")
        walls = [p["wall"] for p in series]
        left.loglog(walls, [max(p["error"], 1e-12) for p in series], style, color="0.3",
                    label=label, mfc="none")
        right.semilogx(walls, [p["band_error"] for p in series], style, color="0.3",
                       mfc="none")
    left.set_xlabel("wall time (s)")
    left.set_ylabel(f"profile L2 (RMS) error vs {reference_cells} cells")
    left.axhline(1e-3, color="0.6", lw=0.8)
    left.legend(fontsize=7)
    right.set_ylim(-0.3, max(3, max(p["band_error"] for p in points) + 1))
    right.set_xlabel("wall time (s)")
    right.set_ylabel(f"|band count - reference| ({reference_cells} cells)")
    left.set_title("demo to saturated bands: profile error")
    right.set_title("band-count error")
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(FIGURE, dpi=110)
    print(f"\nfigure: {FIGURE}")


if __name__ == "__main__":
    main()
