"""The robot in process: determinism, the trace, the curve, rules files,
files written whole, and bad input refused with Python exceptions."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import lcs_robot

SMALL = {"steps": 4000, "eval_steps": 500}


def test_subprocess_is_refused_in_these_tests() -> None:
    # The patch of conftest.py is in place: the package runs without it.
    with pytest.raises(AssertionError, match="a process was started"):
        subprocess.run(["true"])


def test_the_same_seed_gives_the_same_run_and_another_seed_another() -> None:
    a, b = (lcs_robot.train(seed=4, **SMALL) for _ in range(2))
    c = lcs_robot.train(seed=5, **SMALL)
    a.pop("seconds"), b.pop("seconds"), c.pop("seconds")
    assert a == b and a.rules.data == b.rules.data
    assert a != c


def test_the_trace_is_every_cycle_with_bits_as_strings() -> None:
    result = lcs_robot.train(seed=2, trace=True, **SMALL)
    trace = result.trace
    rows = len(trace)
    assert rows == SMALL["steps"]
    steps = np.asarray(trace["step"])
    assert steps.tolist() == list(range(1, rows + 1))
    percepts = list(trace["percept"])
    assert all(len(p) == 16 and set(p) <= {"0", "1"} for p in percepts)
    assert any(p.startswith("0") for p in percepts), "leading zeros kept"
    # The trace's correct moves are the summary's cumulative ratio.
    assert np.mean(np.asarray(trace["correct"], dtype=float)) == pytest.approx(result["cumulative_correct_ratio"])
    own = np.asarray(trace["correct_chase"])
    assert set(own.tolist()) <= {-1, 0, 1}


def test_the_monolithic_trace_has_no_system_columns_filled() -> None:
    trace = lcs_robot.train(mode="monolithic", trace=True, **SMALL).trace
    assert set(np.asarray(trace["correct_chase"]).tolist()) == {-1}
    assert set(trace["posted_avoid"]) == {""}


def test_the_curve_ends_at_the_last_step() -> None:
    result = lcs_robot.train(**SMALL)
    curve = result.curve
    assert curve.dtype == lcs_robot.CURVE_DTYPE
    assert np.all(np.diff(curve["step"]) > 0)
    assert curve["step"][-1] <= SMALL["steps"]
    assert set(curve["phase"]) <= {p["name"] for p in result["phases"]}


def test_rules_round_trip_through_a_file(tmp_path: Path) -> None:
    result = lcs_robot.train(**SMALL)
    path = tmp_path / "kept" / "rules.lcsr"
    result.rules.write(path)
    assert sorted(os.listdir(path.parent)) == ["rules.lcsr"], "no temporary left"
    read = lcs_robot.Rules.read(path)
    assert read.data == result.rules.data
    with pytest.raises(FileExistsError, match="force"):
        result.rules.write(path)
    result.rules.write(path, force=True)
    # The file holds what a rules file holds: a frozen evaluation repeats the training's.
    assert lcs_robot.evaluate(read, steps=500)["exploit_correct_ratio"] == result["exploit_correct_ratio"]


def test_rules_decode_to_a_list_of_rules() -> None:
    rules = lcs_robot.train(**SMALL).rules
    listed = rules.to_list()
    decoded = rules.decoded()
    # The classifier systems' rules, then the default's XCS nodes' (AVOID, FINAL).
    xcs = {node["node"]: node["classifiers"] for node in decoded["xcs_nodes"]}
    assert set(xcs) == {"AVOID", "FINAL"}
    assert {r["system"] for r in listed} == set(decoded["systems"]) | set(xcs)
    assert len(listed) == sum(len(s["rules"]) for s in decoded["systems"].values()) + sum(
        len(c) for c in xcs.values()
    )
    assert {"rule", "strength", "meaning", "count"} <= set(listed[0])
    assert {"condition", "action", "prediction", "numerosity"} <= set(listed[-1])
    assert rules.text().startswith("rules of a modular controller")


def test_xcs_nodes_are_listed_among_the_rules() -> None:
    rules = lcs_robot.train(xcs_nodes=["final"], shaping_threshold=1.0, **SMALL).rules
    xcs = [r for r in rules.to_list() if r.get("learner") == "xcs"]
    assert xcs and {r["system"] for r in xcs} == {"FINAL"}


def test_out_writes_the_cli_files_and_keeps_an_earlier_run(tmp_path: Path) -> None:
    lcs_robot.train(out=tmp_path, **SMALL)
    assert {"curve.csv", "curve.svg", "rules.lcsr", "rules.txt", "path.svg"} <= set(os.listdir(tmp_path))
    with pytest.raises(FileExistsError):
        lcs_robot.train(out=tmp_path, **SMALL)
    lcs_robot.train(out=tmp_path, force=True, **SMALL)


@pytest.mark.parametrize(
    "options, error, message",
    [
        ({"stpes": 10}, TypeError, "unexpected keyword argument \"stpes\""),
        ({"steps": -1}, ValueError, "steps"),
        ({"steps": 10**9}, ValueError, "steps 1000000000: must be at most"),
        ({"numeric": "i8"}, ValueError, "expected one of i16f16"),
        ({"wiring": "cooked"}, ValueError, "expected one of raw, engineered"),
        ({"trainer_random": 1.5}, ValueError, "trainer_random 1.5: must be in"),
        ({"reward": 1e-7}, ValueError, "i16f16 holds it as 0"),
        ({"bid_tax": 2.0}, ValueError, "bid_tax 2: must be"),
        ({"map": "/nonexistent/map.txt"}, FileNotFoundError, "/nonexistent/map.txt"),
        ({"xcs_nodes": ["final"], "mode": "monolithic"}, ValueError, "xcs_nodes FINAL: must be none"),
    ],
)
def test_bad_settings_are_refused_with_a_message(options, error, message) -> None:
    with pytest.raises(error, match=message.replace("(", r"\(")):
        lcs_robot.train(**{**SMALL, **options})


def test_bad_rules_and_bad_evaluations_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        lcs_robot.Rules(b"not a rules file")
    with pytest.raises(FileNotFoundError):
        lcs_robot.evaluate(tmp_path / "missing.lcsr")
    junk = tmp_path / "junk.lcsr"
    junk.write_bytes(b"\x00" * 10)
    with pytest.raises(ValueError, match="junk.lcsr"):
        lcs_robot.evaluate(junk)
    rules = lcs_robot.train(**SMALL).rules
    with pytest.raises(ValueError, match="steps 0"):
        lcs_robot.evaluate(rules, steps=0)
    with pytest.raises(ValueError, match="wiring"):
        lcs_robot.evaluate(rules, wiring="cooked")
    with pytest.raises(ValueError, match="lost_radius"):
        lcs_robot.evaluate(rules, lost_radius=50, steps=10)


def test_every_default_given_by_name_changes_nothing() -> None:
    defaults = lcs_robot.train_defaults()
    assert {"mode", "steps", "wiring", "xcs_nodes", "bid_tax", "lost_radius", "map"} <= set(defaults)
    explicit = lcs_robot.train(**{**defaults, **SMALL})
    implicit = lcs_robot.train(**SMALL)
    explicit.pop("seconds"), implicit.pop("seconds")
    assert explicit == implicit


def test_each_mode_starts_from_its_own_tuning_as_the_command_line_does() -> None:
    modular, holistic = lcs_robot.train_defaults(), lcs_robot.train_defaults("holistic")
    assert (modular["penalty"], holistic["penalty"]) == (3000.0, 0.0)
    assert holistic["explore_uniform"] == pytest.approx(0.05)
    assert lcs_robot.train_defaults("monolithic")["penalty"] == 300.0
    run = lcs_robot.train(**{**SMALL, "mode": "holistic"})
    assert run["training"]["penalty"] == 0.0
    assert run["params"]["bid_tax"] == pytest.approx(0.01)
    with pytest.raises(ValueError, match="mode"):
        lcs_robot.train_defaults("sideways")


def test_the_brigade_and_internal_state_are_options_and_travel_in_the_rules() -> None:
    defaults = lcs_robot.train_defaults()
    assert (defaults["brigade"], defaults["memory"], defaults["reward_at"]) == ("Earned", False, "teacher")
    run = lcs_robot.train(**{**SMALL, "mode": "holistic", "brigade": "Bid", "memory": True})
    assert (run["params"]["brigade"], run["params"]["memory"]) == ("Bid", True)
    assert lcs_robot.evaluate(run.rules, steps=500)["exploit_correct_ratio"] == run["exploit_correct_ratio"]
    with pytest.raises(ValueError, match="brigade"):
        lcs_robot.train(**{**SMALL, "brigade": "Holland"})


def test_the_trace_without_pandas_is_a_structured_array(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "pandas", None)
    trace = lcs_robot.train(trace=True, **SMALL).trace
    assert isinstance(trace, np.ndarray) and trace.dtype.names[:3] == ("step", "phase", "percept")
    assert trace["percept"].dtype.kind == "U" and trace["correct"].dtype == bool


def test_the_trace_with_pandas_is_a_dataframe_of_strings() -> None:
    from conftest import optional

    pandas = optional("pandas", "pandas is not installed")
    trace = lcs_robot.train(trace=True, **SMALL).trace
    assert isinstance(trace, pandas.DataFrame)
    assert all(isinstance(p, str) and len(p) == 16 for p in trace["percept"])
    assert trace["step"].dtype.kind == "i"
