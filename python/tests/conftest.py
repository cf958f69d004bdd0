"""What every test shares: the package must run in process, so each test
runs with ``subprocess`` and ``os``'s process calls patched to raise
(a test marked ``spawns_processes`` is exempt: Ray starts its own
processes). The command line's reference figures come from the CLI binary,
run once per session before any test's patch is in place (a session-scoped
fixture is set up before a test's function-scoped ones)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Callable, Dict, List

import pytest

REPO = Path(__file__).resolve().parents[2]


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "spawns_processes: the test starts processes (Ray), so subprocess is not patched")


class SpawnRefused(AssertionError):
    """A process was started from the package's code."""


@pytest.fixture(autouse=True)
def no_subprocess(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    if request.node.get_closest_marker("spawns_processes"):
        return

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise SpawnRefused(f"a process was started: {args!r}")

    monkeypatch.setattr(subprocess, "Popen", refuse)
    for name in ("system", "popen", "fork", "forkpty", "posix_spawn", "posix_spawnp", "execv", "execve", "execvp"):
        if hasattr(os, name):
            monkeypatch.setattr(os, name, refuse)


def optional(module: str, why: str) -> Any:
    """``module`` imported; when it is not installed, the test is skipped,
    unless ``LCS_PY_ALL`` is set (as ``scripts/test-all`` does), where its
    absence fails the test."""
    if os.environ.get("LCS_PY_ALL"):
        return __import__(module)
    return pytest.importorskip(module, reason=why)


def host_sim_binary() -> Path:
    """The CLI: ``$LCS_HOST_SIM``, else the workspace's debug or release build."""
    named = os.environ.get("LCS_HOST_SIM")
    candidates = [Path(named)] if named else [REPO / "target" / kind / "host-sim" for kind in ("release", "debug")]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(
        "no host-sim binary: build it (cargo build -p host-sim) or set LCS_HOST_SIM; looked at "
        + ", ".join(map(str, candidates))
    )


@pytest.fixture(scope="session")
def cli() -> Callable[..., Dict[str, Any]]:
    """Runs ``host-sim ARGS --json`` and returns its last stdout line as JSON.
    Calls made by session fixtures only (before the patch)."""
    binary = host_sim_binary()
    run = subprocess.run

    def call(*args: str) -> Dict[str, Any]:
        done = run([str(binary), *args, "--json"], capture_output=True, text=True, check=False)
        assert done.returncode == 0, f"host-sim {' '.join(args)} failed:\n{done.stderr}"
        return json.loads(done.stdout.strip().splitlines()[-1])

    return call


#: The training both sides run: small, and not the defaults.
TRAIN_RUNS: List[Dict[str, Any]] = [
    {"seed": 3, "numeric": "i16f16", "steps": 12000, "eval_steps": 2000},
    {"seed": 5, "numeric": "f32", "steps": 8000, "eval_steps": 1500, "mode": "holistic", "wiring": "engineered"},
    {"seed": 2, "numeric": "i20f12", "steps": 6000, "eval_steps": 1000, "mode": "monolithic", "bid_tax": 0.2},
    # From episode outcomes alone, a cost on every cycle.
    {"seed": 4, "numeric": "i16f16", "steps": 6000, "eval_steps": 1000, "mode": "holistic",
     "reward_at": "episode-end", "reward": 1000, "cycle_cost": 1},
]


def flags(run: Dict[str, Any]) -> List[str]:
    """A run's keyword arguments as ``host-sim`` flags."""
    out = []
    for key, value in run.items():
        out += [f"--{key.replace('_', '-')}", str(value)]
    return out


@pytest.fixture(scope="session")
def cli_runs(cli: Callable[..., Dict[str, Any]], tmp_path_factory: pytest.TempPathFactory) -> List[Dict[str, Any]]:
    """Each of :data:`TRAIN_RUNS` by the CLI: its ``train --json``, its rules
    file, and ``eval --json`` and ``show --json`` of that file."""
    results = []
    for k, run in enumerate(TRAIN_RUNS):
        out = tmp_path_factory.mktemp(f"cli-run-{k}")
        trained = cli("train", *flags(run), "--out", str(out))
        rules = str(out / "rules.lcsr")
        evaluated = cli("eval", "--rules", rules, "--steps", "1500")
        generated = cli("eval", "--rules", rules, "--steps", "500", "--generated", "2", "--seed", "9")
        shown = cli("show", "--rules", rules)
        results.append(
            {"run": run, "train": trained, "rules": rules, "eval": evaluated, "generated": generated, "show": shown}
        )
    return results
