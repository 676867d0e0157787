"""Run every script in examples/ and check that it draws a picture."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
TIMEOUT = 120  # seconds per script


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT), *filter(None, [env.get("PYTHONPATH")])]
    )
    env["PDEBAND_EXAMPLE_OUTPUT"] = str(tmp_path)
    env["PDEBAND_EXAMPLE_QUICK"] = "1"  # examples shorten their runs
    env["MPLBACKEND"] = "Agg"
    result = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, env=env,
        capture_output=True, text=True, timeout=TIMEOUT,
    )
    assert result.returncode == 0, f"stdout:\n{result.stdout}\nstderr:\n{result.stderr}"
    pngs = list(tmp_path.glob("*.png"))
    assert pngs, f"{script.name} wrote no PNG in {tmp_path}; stdout:\n{result.stdout}"
    assert all(p.stat().st_size > 0 for p in pngs)


def test_examples_exist():
    assert EXAMPLES, "no scripts in examples/"
