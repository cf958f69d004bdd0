"""A sweep over seeds and a setting: Ray tasks (a local Ray instance)
return the same table as the sequential run, through the example script
docs/python-ray-sweep.py."""

from __future__ import annotations

import runpy

from conftest import REPO, optional
import pytest

from lcs_robot import sweep


def test_a_grid_is_every_seed_with_every_value() -> None:
    runs = sweep.grid([1, 2], trainer_random=[0.3, 0.5], wiring=["raw"])
    assert runs == [
        {"seed": 1, "trainer_random": 0.3, "wiring": "raw"},
        {"seed": 1, "trainer_random": 0.5, "wiring": "raw"},
        {"seed": 2, "trainer_random": 0.3, "wiring": "raw"},
        {"seed": 2, "trainer_random": 0.5, "wiring": "raw"},
    ]


@pytest.mark.spawns_processes
def test_the_ray_sweep_gives_the_sequential_table() -> None:
    optional("ray", "Ray is not installed: pip install 'ray>=2'")
    example = runpy.run_path(str(REPO / "docs" / "python-ray-sweep.py"))
    small = ["--seeds", "3", "--steps", "3000", "--eval-steps", "400"]
    with_ray = example["main"](small)
    sequential = example["main"]([*small, "--sequential"])
    assert with_ray == sequential
    assert [(row["seed"], row["trainer_random"]) for row in with_ray] == [
        (seed, value) for seed in (1, 2, 3) for value in (0.25, 0.5)
    ]
    # The runs differ: the table is not one run repeated.
    assert len({row["exploit_correct_ratio"] for row in with_ray}) > 1
