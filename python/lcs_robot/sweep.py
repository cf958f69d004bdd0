"""Sweeps of the robot's training over seeds and settings, one run a
task: :func:`run_sequential` in this process, :func:`run_with_ray` as Ray
tasks (``ray.remote``), on this machine after ``ray.init()`` or on a
cluster after ``ray.init(address=...)``. Both return the same table for
the same runs: each run is deterministic, so where it runs does not change
its figures.

Ray is optional (``pip install "ray>=2"``); this module imports it only in
:func:`run_with_ray`.
"""

from __future__ import annotations

import itertools
from typing import Any, Dict, Iterable, List, Mapping, Sequence

from .robot import train

#: The figures of a run kept in the table, as ``train``'s JSON names them.
FIGURES = ("exploit_correct_ratio", "catch_rate_vs_teacher", "catches", "losses")


def grid(seeds: Iterable[int], **values: Sequence[Any]) -> List[Dict[str, Any]]:
    """Every combination of a seed and one value of each setting: the runs
    of a sweep, as :func:`train`'s keyword arguments (``seed`` among them)."""
    names = sorted(values)
    runs = []
    for seed in seeds:
        for combination in itertools.product(*(values[name] for name in names)):
            runs.append({"seed": seed, **dict(zip(names, combination))})
    return runs


def run_one(run: Mapping[str, Any], figures: Sequence[str] = FIGURES) -> Dict[str, Any]:
    """Trains ``run`` (``train``'s keyword arguments) and returns its row:
    the settings and the ``figures`` of its result."""
    result = train(**run)
    return {**run, **{name: result[name] for name in figures}}


def run_sequential(runs: Sequence[Mapping[str, Any]], figures: Sequence[str] = FIGURES) -> List[Dict[str, Any]]:
    """The table of ``runs``, one after another in this process."""
    return [run_one(run, figures) for run in runs]


def run_with_ray(runs: Sequence[Mapping[str, Any]], figures: Sequence[str] = FIGURES) -> List[Dict[str, Any]]:
    """The table of ``runs``, each a Ray task, rows in the order of ``runs``.

    Call ``ray.init()`` first (local: one worker a core) or
    ``ray.init(address="ray://HEAD:10001")`` (a cluster whose nodes have
    ``lcs-robot`` installed); without it Ray starts a local instance. Each
    task asks for one CPU, so a cluster runs as many at once as it has cores.
    """
    import ray

    remote = ray.remote(num_cpus=1)(run_one)
    return ray.get([remote.remote(dict(run), tuple(figures)) for run in runs])
