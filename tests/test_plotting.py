"""Tests of pdeband.plotting: headless pictures of free surfaces."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pdeband import BagnoldSurface, Drum, Material, NewtonSurface, Operation, ParameterError
from pdeband.plotting import plot_free_surfaces

ROOT = Path(__file__).resolve().parents[1]
DRUM = Drum(0.15, 0.285, 0.63)
OPERATION = Operation.from_rpm(54, fill=0.4137)


@pytest.fixture(scope="module")
def bagnold():
    return BagnoldSurface(DRUM, OPERATION, Material(), "omega-rev-per-s").solve(0.56)


@pytest.fixture(scope="module")
def newton():
    material = Material(flowing_layer_depth=0.0825)
    return NewtonSurface(DRUM, OPERATION, material, "as-printed").solve(0.62)


def _ink_statistics(path: Path) -> tuple[float, float]:
    """Fraction of non-white pixels and standard deviation of the image."""
    image = mpimg.imread(path)
    rgb = image[..., :3]
    non_white = np.any(rgb < 0.95, axis=-1)
    return float(non_white.mean()), float(rgb.std())


def test_writes_png_that_is_not_blank(tmp_path, bagnold, newton):
    fig = plot_free_surfaces([bagnold, newton], title="base case")
    assert isinstance(fig, Figure)
    FigureCanvasAgg(fig)  # render with Agg explicitly, no pyplot involved
    path = tmp_path / "surfaces.png"
    fig.savefig(path, dpi=80)
    assert path.stat().st_size > 0
    ink, spread = _ink_statistics(path)
    assert ink > 0.02
    assert spread > 0
    ax = fig.axes[0]
    assert ax.get_title() == "base case"
    assert ax.get_legend() is not None
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts[:2] == ["bagnold, \u03bc = 0.56", "newton, \u03bc = 0.62"]
    assert {"toe", "shoulder", "inflection"} <= set(texts)


def test_single_profile_without_extras_draws_less(tmp_path, bagnold):
    full = plot_free_surfaces(bagnold)
    bare = plot_free_surfaces(bagnold, show_chord=False, show_landmarks=False)
    # drum, axis mark, profile, chord, 3 landmarks versus drum, axis mark, profile
    assert len(full.axes[0].lines) == 7
    assert len(bare.axes[0].lines) == 3
    path = tmp_path / "bare.png"
    bare.savefig(path, dpi=60)
    ink, spread = _ink_statistics(path)
    assert ink > 0.01 and spread > 0


def test_draws_into_given_axes(bagnold):
    fig = Figure()
    ax = fig.add_subplot()
    returned = plot_free_surfaces([bagnold], ax=ax, labels=["base"])
    assert returned is fig
    assert len(fig.axes) == 1
    assert [t.get_text() for t in ax.get_legend().get_texts()][0] == "base"
    assert ax.get_aspect() == 1.0


def test_units_metres(bagnold):
    fig = plot_free_surfaces(bagnold, units="m")
    ax = fig.axes[0]
    radius = DRUM.radius
    for low, high in (ax.get_xlim(), ax.get_ylim()):
        assert low == pytest.approx(-radius, rel=0.1)
        assert high == pytest.approx(radius, rel=0.1)
    profile_line = ax.lines[2]
    x_m, _, _ = bagnold.sample_m()
    np.testing.assert_allclose(profile_line.get_xdata(), x_m)
    assert "[m]" in ax.get_xlabel()


def test_normalised_limits(bagnold):
    ax = plot_free_surfaces(bagnold).axes[0]
    assert ax.get_xlim() == pytest.approx((-1.06, 1.06))


def test_empty_sequence_draws_drum_only():
    fig = plot_free_surfaces([])
    assert len(fig.axes[0].lines) == 2
    assert fig.axes[0].get_legend() is None


def test_cmap_colors_profiles_in_order(bagnold, newton):
    ax = plot_free_surfaces([bagnold, newton], cmap="viridis", show_landmarks=False).axes[0]
    first, second = ax.lines[2].get_color(), ax.lines[4].get_color()
    assert first != second


@pytest.mark.parametrize(
    "kwargs",
    [{"units": "inches"}, {"labels": ["one", "two"]}, {"cmap": "no-such-map"}],
)
def test_bad_arguments(bagnold, kwargs):
    with pytest.raises(ParameterError):
        plot_free_surfaces(bagnold, **kwargs)


def test_empty_sequence_in_metres_is_rejected():
    with pytest.raises(ParameterError):
        plot_free_surfaces([], units="m")


def test_import_does_not_load_pyplot():
    code = "import sys, pdeband.plotting; sys.exit('matplotlib.pyplot' in sys.modules)"
    env = dict(os.environ)
    env.pop("MPLBACKEND", None)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, timeout=60
    )
    assert result.returncode == 0, result.stderr.decode()
