"""Small one-parameter studies run one after another (the thesis's figures).

:func:`run_study` runs a preset at several values of one scene key and returns
the summaries and stored runs; :func:`plot_study` draws their kymographs side by
side, as the thesis's figures 5.1 to 5.7 do. For many points on many cores,
use the sweeps of :mod:`pdeband.sweep` instead.

.. autosummary::
   :nosignatures:

   StudyPoint
   run_study
   plot_study
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .errors import PdebandError
from .run import run_scene
from .scene import load_scene
from .storage import RunData, read_run

QUICK_SETTINGS = ["numerics.cells=64", "output.frames=20"]
"""Overrides for a quick run (used when ``PDEBAND_EXAMPLE_QUICK=1``)."""


@dataclass
class StudyPoint:
    """One value of a study.

    Attributes:
        label: Legend text, e.g. ``"d = 3 mm"``.
        overrides: The ``section.key=value`` overrides of this point.
        summary: The run summary (``None`` if the point failed).
        run: The stored run (``None`` if it failed).
        error: The error message if the point failed.
    """

    label: str
    overrides: list[str]
    summary: dict | None = None
    run: RunData | None = None
    error: str = ""


def quick() -> bool:
    """bool: Whether examples should run short (``PDEBAND_EXAMPLE_QUICK=1``)."""
    return os.environ.get("PDEBAND_EXAMPLE_QUICK") == "1"


def run_study(
    preset: str,
    points: Sequence[tuple[str, Sequence[str]]],
    out_dir: str | Path,
    *,
    common: Sequence[str] = (),
) -> list[StudyPoint]:
    """Run a preset at several settings, one after another.

    Args:
        preset: Preset name or scene file.
        points: ``(label, overrides)`` per point.
        out_dir: Directory; each point writes into a subdirectory.
        common: Overrides applied to every point (before the point's own).

    Returns:
        list of StudyPoint: One per point, with its summary and run, or the
        error that stopped it (an infeasible free surface, say).
    """
    out_dir = Path(out_dir)
    extra = list(common) + (QUICK_SETTINGS if quick() else [])
    results = []
    for index, (label, overrides) in enumerate(points):
        point = StudyPoint(label, [*extra, "output.pictures=false", "output.progress=false",
                                   *overrides])
        try:
            summary = run_scene(load_scene(preset, point.overrides), out_dir / f"point-{index}")
            point.summary = summary
            point.run = read_run(summary["run_file"])
        except PdebandError as err:
            point.error = str(err)
        results.append(point)
    return results


def plot_study(points: Sequence[StudyPoint], title: str, *, time_scale: str = "linear"):
    """Kymographs of a study side by side.

    Args:
        points: From :func:`run_study`.
        title: Figure title.
        time_scale: ``"linear"`` or ``"log"`` time axes.

    Returns:
        matplotlib.figure.Figure: The figure.
    """
    from matplotlib.figure import Figure

    from .plotting import plot_kymograph

    figure = Figure(figsize=(4.2 * len(points), 4.2), layout="constrained")
    axes = figure.subplots(1, len(points), squeeze=False)[0]
    for ax, point in zip(axes, points, strict=True):
        if point.run is None:
            ax.text(0.5, 0.5, f"{point.label}\n{point.error[:120]}", ha="center", va="center",
                    wrap=True, transform=ax.transAxes, fontsize=8)
            ax.set_axis_off()
            continue
        plot_kymograph(point.run, ax=ax, mode="dominant", time_scale=time_scale)
        summary = point.summary
        ax.set_title(f"{point.label}: {summary['bands_final']} bands")
    figure.suptitle(title)
    return figure


def save_figure(figure, name: str) -> Path:
    """Save an example's figure into ``$PDEBAND_EXAMPLE_OUTPUT`` (or here).

    Args:
        figure: The figure.
        name: File name.

    Returns:
        Path: Where it was written.
    """
    directory = Path(os.environ.get("PDEBAND_EXAMPLE_OUTPUT", "."))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    figure.savefig(path, dpi=110)
    print(f"wrote {path.resolve()}")
    return path
