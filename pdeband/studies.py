"""Small one-parameter studies run one after another (the thesis's figures).

:func:`run_study` runs a preset at several values of one scene key and returns
the summaries and stored runs; :func:`plot_study` draws their kymographs side by
side, as the thesis's figures 5.1 to 5.7 do. For many points on many cores,
use the sweeps of :mod:`pdeband.sweep` instead.

The examples that redraw the thesis's results (``examples/table_4_1_*.py``,
``examples/fig_5_*.py``) share the rest: :func:`thesis_study` runs one or more
rows of points in a scratch directory, prints a Markdown table per row
(:func:`study_table`: coefficient, predicted and measured bands and onset, the
thesis's remark) and saves the kymographs of :func:`plot_study_rows`.
:func:`developed_bands` and :func:`measured_onset` read a point's band records;
:func:`strength_exponent` fits ``K ~ x^a`` over a study.

.. autosummary::
   :nosignatures:

   StudyPoint
   run_study
   plot_study
   developed_bands
   measured_onset
   markdown_table
   study_table
   plot_study_rows
   thesis_study
   strength_exponent
"""

from __future__ import annotations

import math
import os
import tempfile
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import zip_longest
from pathlib import Path

import numpy as np

from .errors import PdebandError
from .run import run_scene
from .scene import load_scene
from .storage import RunData, read_run

QUICK_SETTINGS = ["numerics.cells=64", "output.frames=20"]
"""Overrides for a quick run (used when ``PDEBAND_EXAMPLE_QUICK=1``)."""

ONSET_PURITY = 0.6
"""Band purity from which two-species bands count as developed (as in ``pdeband.sweep``)."""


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


def _developed(point: StudyPoint) -> np.ndarray:
    """Mask of the band records of a point whose bands have developed."""
    bands = point.run.bands
    n = point.run.concentrations.shape[1]
    # ONSET_PURITY for two species: the same fraction of the way from 1/n to 1
    threshold = 1 / n + (ONSET_PURITY - 0.5) / 0.5 * (1 - 1 / n)
    return np.asarray(bands["purity"]) >= threshold - 1e-12


def developed_bands(point: StudyPoint, frame: int = -1) -> int | None:
    """The band count of a band record, or 0 if the bands there have not developed.

    Seeded noise about a uniform mixture splits into many runs of each
    species, which the band detector counts; their purity (width-weighted mean
    of the leading concentration) stays near ``1/n`` for ``n`` species. A
    record counts as developed when its purity has gone a fifth of the way
    from ``1/n`` to 1: :data:`ONSET_PURITY` = 0.6 for two species, 0.47 for
    three, 0.4 for four. Otherwise it counts as mixed: 0 bands. A drum filled
    by one species is one band.

    Args:
        point: A study point.
        frame: Index of the band record (default: the last).

    Returns:
        int or None: The count; ``None`` if the point failed or has no records.
    """
    if point.run is None or not len(point.run.bands.get("count", [])):
        return None
    return int(point.run.bands["count"][frame]) if _developed(point)[frame] else 0


def measured_onset(point: StudyPoint) -> float | None:
    """The first stored time from which there are more than one developed band to the end.

    Developed as in :func:`developed_bands`. For two species and bands that do
    not dissolve again this is the rule of ``pdeband.sweep``'s measured onset
    (the first time with purity :data:`ONSET_PURITY` or more); requiring the
    bands to last keeps a passing flicker of the majority (a wall layer
    dipping below one half, say) from counting. It is resolved to the spacing
    of the stored frames.

    Args:
        point: A study point.

    Returns:
        float or None: Time in s; ``None`` if bands never developed, did not
        last, or the point failed.
    """
    if point.run is None or not len(point.run.bands.get("count", [])):
        return None
    bands = point.run.bands
    banded = (np.asarray(bands["count"]) > 1) & _developed(point)
    if not banded[-1]:
        return None
    first = len(banded) - int(np.argmin(banded[::-1])) if not banded.all() else 0
    return float(bands["times"][first])


def _number(value: float | None, digits: int = 3) -> str:
    """A number for a table: ``-`` if missing or not finite."""
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.{digits}g}"


def markdown_table(header: Sequence[str], body: Sequence[Sequence[object]]) -> str:
    """A Markdown table.

    Args:
        header: Column titles.
        body: Rows of cells (printed with ``str``).

    Returns:
        str: The table, one line per row.
    """
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in body]
    return "\n".join(lines)


def study_table(points: Sequence[StudyPoint], thesis: Sequence[str] = ()) -> str:
    """What a study measured, one row per point, as a Markdown table.

    Columns: the point, the segregation strength ``K``, the bands that linear
    stability expects and those found at the end (0: still mixed, see
    :func:`developed_bands`), the predicted and measured onset
    (:func:`measured_onset`), the end time, and the thesis's remark.

    Args:
        points: From :func:`run_study`.
        thesis: The thesis's remark per point (optional).

    Returns:
        str: The table.
    """
    header = ["case", "K [m^2/s]", "expected bands", "bands at the end", "predicted onset [s]",
              "measured onset [s]", "end time [s]", "thesis"]
    body = []
    for point, remark in zip_longest(points, thesis[: len(points)], fillvalue=""):
        if point.summary is None:
            body.append([point.label, "failed: " + point.error.split("\n")[0][:90],
                         *["-"] * 5, remark])
            continue
        prediction = point.summary["prediction"]
        body.append([
            point.label, _number(prediction["segregation_strength"]),
            _number(prediction["expected_bands"]), _number(developed_bands(point)),
            _number(prediction["onset_time_s"]), _number(measured_onset(point)),
            _number(point.summary["t_final"]), remark,
        ])
    return markdown_table(header, body)


def _draw_point(ax, point: StudyPoint, time_scale: str, zoom, mark_onset: bool) -> None:
    """One kymograph panel, or the error that stopped the point."""
    from .plotting import plot_kymograph

    if point.run is None:
        error = textwrap.shorten(point.error, 400, placeholder=" ...")
        ax.text(0.5, 0.5, f"{point.label}\n\n{error}", ha="center", va="center",
                wrap=True, transform=ax.transAxes, fontsize=7)
        ax.set_axis_off()
        return
    binary = point.run.concentrations.shape[1] == 2
    plot_kymograph(point.run, ax=ax, mode="continuous" if binary else "dominant",
                   time_scale=time_scale)
    onset = point.summary["prediction"].get("onset_time_s")
    if mark_onset and onset and onset <= point.summary["t_final"]:
        ax.axhline(onset, color="white", ls="--", lw=0.8)
    if zoom is not None:
        ax.set_xlim(*zoom)
    count = developed_bands(point)
    found = "mixed" if count == 0 else f"{count} band" + ("" if count == 1 else "s")
    ax.set_title(f"{point.label}: {found}", fontsize=10)


def plot_study_rows(
    rows: Sequence[tuple[str, Sequence[StudyPoint]]],
    title: str,
    *,
    time_scale: str = "linear",
    columns: int | None = None,
    figure=None,
    zoom: tuple[float, float] | None = None,
    mark_onset: bool = True,
):
    """Kymographs of one or more studies, one block of panels per study.

    Two species are drawn as the concentration of the first (the mixture
    turning into bands), more as the dominant species. A failed point shows
    its error text instead. The title of a panel gives the developed bands of
    the last frame (:func:`developed_bands`); a dashed white line marks the
    predicted onset (where there is one and ``mark_onset`` is set).

    Args:
        rows: ``(row title, points)`` per study.
        title: Title of the figure.
        time_scale: ``"linear"`` or ``"log"`` time axes.
        columns: Panels per line (default: the longest row); longer rows wrap.
        figure: A matplotlib Figure or SubFigure to draw into (default: a new one).
        zoom: Range of ``z`` in cm to show (default: the whole drum).
        mark_onset: Whether to mark the predicted onset.

    Returns:
        The figure (or subfigure) drawn into.
    """
    from matplotlib.figure import Figure

    columns = columns or max(len(points) for _, points in rows)
    lines = [max(1, math.ceil(len(points) / columns)) for _, points in rows]
    if figure is None:
        figure = Figure(figsize=(4.2 * columns, 3.7 * sum(lines) + 0.6), layout="constrained")
    blocks = figure.subfigures(len(rows), 1, height_ratios=lines, squeeze=False)[:, 0]
    for block, (row_title, points), count in zip(blocks, rows, lines, strict=True):
        axes = block.subplots(count, columns, squeeze=False).ravel()
        for ax, point in zip_longest(axes, points):
            if point is None:
                ax.set_axis_off()
            else:
                _draw_point(ax, point, time_scale, zoom, mark_onset)
        if row_title:
            block.suptitle(row_title, fontsize=11)
    figure.suptitle(title, fontsize=13)
    return figure


def thesis_study(
    preset: str,
    rows: Mapping[str, Sequence[tuple[str, Sequence[str]]]],
    title: str,
    output: str,
    *,
    thesis: Sequence[str] = (),
    common: Sequence[str] = (),
    time_scale: str = "linear",
    columns: int | None = None,
    **plot_options,
) -> dict[str, list[StudyPoint]]:
    """Run, report and draw a thesis figure: one or more rows of points.

    Every row runs with :func:`run_study` in a scratch directory (the runs are
    kept in memory), prints its :func:`study_table` under its title and the
    kymographs of all rows are saved with :func:`save_figure`.

    Args:
        preset: Preset name or scene file.
        rows: Row title -> ``(label, overrides)`` per point.
        title: Figure title.
        output: File name of the PNG.
        thesis: The thesis's remark per point (the same for every row).
        common: Overrides applied to every point.
        time_scale: ``"linear"`` or ``"log"`` time axes.
        columns: Panels per line of the figure.
        **plot_options: ``zoom`` and ``mark_onset`` of :func:`plot_study_rows`.

    Returns:
        dict: Row title -> the row's study points.
    """
    results = {}
    with tempfile.TemporaryDirectory() as scratch:
        for index, (row_title, points) in enumerate(rows.items()):
            results[row_title] = run_study(preset, points, Path(scratch) / f"row-{index}",
                                           common=common)
            print(f"\n{row_title}\n\n{study_table(results[row_title], thesis)}")
    figure = plot_study_rows(list(results.items()), title, time_scale=time_scale,
                             columns=columns, **plot_options)
    save_figure(figure, output)
    return results


def strength_exponent(points: Sequence[StudyPoint], values: Sequence[float]) -> float | None:
    """The exponent ``a`` of ``K ~ x^a`` over a study, from a least-squares fit in log-log.

    Args:
        points: From :func:`run_study` (failed points and ``K <= 0`` are left out).
        values: The parameter ``x`` at each point (> 0).

    Returns:
        float or None: ``d ln K / d ln x``; ``None`` with fewer than two usable points.
    """
    pairs = [
        (math.log(x), math.log(p.summary["prediction"]["segregation_strength"]))
        for p, x in zip(points, values, strict=True)
        if p.summary and p.summary["prediction"]["segregation_strength"] > 0 and x > 0
    ]
    if len(pairs) < 2:
        return None
    return float(np.polyfit(*zip(*pairs, strict=True), 1)[0])
