"""The package's robot and the command line give the same figures for the
same settings and seed: train, eval (on the CLI's rules file and on the
package's own) and show."""

from __future__ import annotations

from typing import Any, Dict, List

import pytest

import lcs_robot

from conftest import TRAIN_RUNS


def without_time(summary: Dict[str, Any]) -> Dict[str, Any]:
    """``summary`` less ``seconds``, the one figure a rerun changes."""
    return {k: v for k, v in summary.items() if k != "seconds"}


@pytest.mark.parametrize("index", range(len(TRAIN_RUNS)))
def test_train_gives_the_cli_figures(cli_runs: List[Dict[str, Any]], index: int) -> None:
    reference = cli_runs[index]
    result = lcs_robot.train(**reference["run"])
    assert "seconds" in result and "seconds" in reference["train"]
    assert without_time(result) == without_time(reference["train"])
    # The same rules, byte for byte, as the CLI wrote.
    assert result.rules.data == lcs_robot.Rules.read(reference["rules"]).data


@pytest.mark.parametrize("index", range(len(TRAIN_RUNS)))
def test_evaluate_gives_the_cli_figures(cli_runs: List[Dict[str, Any]], index: int) -> None:
    reference = cli_runs[index]
    assert lcs_robot.evaluate(reference["rules"], steps=1500) == reference["eval"]
    generated = lcs_robot.evaluate(reference["rules"], steps=500, generated=2, seed=9)
    assert generated == reference["generated"]
    assert len(generated["map_ratios"]) == 2


def test_show_gives_the_cli_object(cli_runs: List[Dict[str, Any]]) -> None:
    for reference in cli_runs:
        assert lcs_robot.Rules.read(reference["rules"]).decoded() == reference["show"]
