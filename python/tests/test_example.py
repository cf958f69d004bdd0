"""The notebook example, docs/python-example.py, runs end to end (fewer
training cycles) and draws its learning curve."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

from conftest import REPO, optional


# matplotlib builds its font cache with fc-list the first time: the one
# process started, not by the package.
@pytest.mark.spawns_processes
def test_the_example_trains_plots_and_scores(tmp_path: Path) -> None:
    matplotlib = optional("matplotlib", "matplotlib is not installed")
    matplotlib.use("Agg", force=True)
    optional("pandas", "pandas is not installed")
    example = runpy.run_path(str(REPO / "docs" / "python-example.py"))
    figure = tmp_path / "curve.png"
    out = example["main"](["--steps", "6000", "--figure", str(figure)])
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert figure.stat().st_size > 10_000
    assert out["score"] >= 0.95
    assert out["result"]["steps"] == 6000
