"""The paper's robot, as ``host-sim train``, ``eval`` and ``show`` run it,
in this process: :func:`train` and :func:`evaluate` return the same JSON
objects as ``--json`` (built by the same Rust functions), :class:`Rules`
reads, writes and decodes rules files, and a training's trace is the rows of
``train --trace`` as a NumPy structured array (a pandas DataFrame when
pandas is installed).
"""

from __future__ import annotations

import copy
import json
import os
import warnings
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _native

PathLike = Union[str, "os.PathLike[str]"]

#: The dtype of :attr:`TrainResult.curve`: one row a curve point.
CURVE_DTYPE = np.dtype([("phase", "U16"), ("step", "i8"), ("cumulative", "f8"), ("window", "f8")])

#: Trace columns that hold a count, and flags read as booleans; the rest
#: are bit strings, kept as strings so that ``0010`` stays ``0010``.
_COUNT_COLUMNS = {"step"}
_FLAG_COLUMNS = {"teacher_drives", "correct"}
# The CSV marks every bit string with a "b" (docs/trace.md), so that a reader
# guessing types keeps it as text; the arrays hold the bits alone.
_BITS_MARK = "b"


def _bits(cell: str) -> str:
    return " ".join(entry[len(_BITS_MARK):] if entry.startswith(_BITS_MARK) else entry for entry in cell.split(" "))


def _is_bits(name: str) -> bool:
    return name in ("percept", "controller_move", "executed_move") or name.startswith(("posted_", "list_"))


class Rules:
    """A rules file's bytes (as ``train`` writes ``rules.lcsr``), checked
    when made: ``ValueError`` for bytes that are not a rules file."""

    def __init__(self, data: bytes, name: str = "rules in memory") -> None:
        self.data = bytes(data)
        self.name = name
        self._decoded = json.loads(_native.show_json(self.data, name))

    @classmethod
    def read(cls, path: PathLike) -> "Rules":
        """The rules file at ``path`` (``OSError`` if it cannot be read)."""
        return cls(_native.read_rules(os.fspath(path)), os.fspath(path))

    def write(self, path: PathLike, force: bool = False) -> None:
        """Writes the file to ``path``: into a temporary beside it, renamed
        over it; an existing file is replaced only with ``force``
        (``FileExistsError`` otherwise)."""
        warning = _native.write_rules(os.fspath(path), self.data, force)
        if warning is not None:
            warnings.warn(warning, RuntimeWarning, stacklevel=2)

    def decoded(self) -> Dict[str, Any]:
        """``host-sim show --json``'s object: the header's settings and,
        per system, its distinct rules decoded."""
        return copy.deepcopy(self._decoded)

    def to_list(self) -> List[Dict[str, Any]]:
        """Every distinct rule as a dict, strongest first within each
        system: ``show --json``'s rule fields and ``system``; then the XCS
        nodes' macro-classifiers with ``system`` and ``learner: "xcs"``."""
        rules: List[Dict[str, Any]] = []
        for system, content in self._decoded["systems"].items():
            rules.extend({"system": system, **rule} for rule in content["rules"])
        for node in self._decoded["xcs_nodes"]:
            rules.extend({"system": node["node"], "learner": "xcs", **c} for c in node["classifiers"])
        return rules

    def text(self) -> str:
        """The rules as ``host-sim show`` prints them (``rules.txt``)."""
        return _native.show_text(self.data, self.name)

    def __repr__(self) -> str:
        d = self._decoded
        return f"<Rules {self.name!r}: {d['mode']}, {d['numeric']}, seed {d['seed']}, {d['steps']} steps>"


class TrainResult(dict):
    """``host-sim train --json``'s object (a plain ``dict``: ``==`` and
    ``json.dumps`` treat it as one), with what the files hold beside it:

    - ``rules``: the trained :class:`Rules`;
    - ``curve``: the learning curve (``curve.csv``), a structured array of
      :data:`CURVE_DTYPE`;
    - ``trace``: with ``train(trace=True)``, every cycle's ``train --trace``
      row (a DataFrame when pandas is installed), else ``None``;
    - ``warnings``: what writing ``out`` warned of.
    """

    rules: Rules
    curve: np.ndarray
    trace: Any
    warnings: List[str]


def train_defaults(mode: str = "modular") -> Dict[str, Any]:
    """Every option :func:`train` takes, with its default (``train``'s
    flags') for a run of ``mode``: each mode starts from its own penalty
    and engine parameters (``docs/tuning.md``)."""
    return json.loads(_native.train_defaults(mode))


def train(
    *,
    seed: int = 1,
    numeric: str = "i16f16",
    trace: bool = False,
    out: Optional[PathLike] = None,
    force: bool = False,
    **options: Any,
) -> TrainResult:
    """Trains the robot as ``host-sim train --seed SEED --numeric NUMERIC``
    with the same options, and returns its ``--json`` object.

    ``options`` are ``train``'s flags with ``_`` for ``-``: ``mode``
    (``"modular"``, ``"holistic"``, ``"monolithic"``), ``steps``,
    ``eval_steps``, ``wiring`` (``"raw"``, ``"engineered"``), ``inputs``,
    ``xcs_nodes`` (a list, such as ``["avoid", "final"]``), ``vary`` (a
    list of ``"relocate"``, ``"random-maps"``, ``"none"``), ``map`` and
    ``maps`` (paths), the world's (``lost_radius``, ...), the engine's
    parameters (``bid_tax``, ``credit="ActionSet"``, ...);
    :func:`train_defaults` lists them all. An unknown name is a
    ``TypeError``, a bad value a ``ValueError`` naming it.

    ``trace=True`` keeps every cycle (``docs/trace.md`` says what each
    column means). ``out`` writes ``train``'s files into that directory, as
    the command line does (an earlier run's files replaced only with
    ``force``).
    """
    summary, rules, curve, rows, written = _native.train(
        json.dumps(options), seed, numeric, trace, None if out is None else os.fspath(out), force
    )
    result = TrainResult(json.loads(summary))
    result.rules = Rules(rules, "rules of this training")
    result.curve = np.array(curve, dtype=CURVE_DTYPE)
    result.trace = None if rows is None else trace_table(_native.trace_header(), rows)
    result.warnings = list(written)
    for warning in written:
        warnings.warn(warning, RuntimeWarning, stacklevel=2)
    return result


def trace_table(header: str, rows: Sequence[str]) -> Any:
    """``train --trace`` rows as a structured array: ``step`` an int,
    ``teacher_drives`` and ``correct`` booleans, ``correct_<system>`` an
    int8 (1 right, 0 wrong, -1 for a system the controller lacks), every
    other column a string (the bits without the CSV's ``b`` mark, leading
    zeros kept; an empty string for a system the controller lacks). A pandas DataFrame of the same
    columns when pandas is installed."""
    names = header.split(",")
    cells = [row.split(",") for row in rows]
    columns = list(zip(*cells)) if cells else [() for _ in names]
    arrays = []
    for name, column in zip(names, columns):
        if name in _COUNT_COLUMNS:
            arrays.append(np.array(column, dtype=np.int64))
        elif name in _FLAG_COLUMNS:
            arrays.append(np.array(column, dtype=np.int8).astype(bool))
        elif name.startswith("correct_"):
            arrays.append(np.array([int(c) if c else -1 for c in column], dtype=np.int8))
        elif _is_bits(name):
            arrays.append(np.array([_bits(c) for c in column], dtype=str))
        else:
            arrays.append(np.array(column, dtype=str))
    table = np.empty(len(cells), dtype=[(name, array.dtype) for name, array in zip(names, arrays)])
    for name, array in zip(names, arrays):
        table[name] = array
    try:
        import pandas
    except ImportError:
        return table
    return pandas.DataFrame(table)


def evaluate(
    rules: Union[Rules, PathLike],
    *,
    map: Optional[PathLike] = None,
    maps: Optional[Sequence[PathLike]] = None,
    generated: Optional[int] = None,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    wiring: Optional[str] = None,
    config: Optional[PathLike] = None,
    emergency_radius: Optional[int] = None,
    lost_radius: Optional[int] = None,
    object_period: Optional[int] = None,
    episode_limit: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs ``rules`` (a :class:`Rules`, or a rules file's path) frozen as
    ``host-sim eval --rules RULES`` with the same flags, and returns its
    ``--json`` object.

    ``map`` is a map file (default: the built-in paper map), ``maps`` map
    files to evaluate on each instead, ``generated`` a number of generated
    maps instead; ``seed`` the worlds' seed (default: the one the training
    evaluated in), ``steps`` the frozen cycles (default 20000), ``wiring``
    the wiring the rules must have; ``config`` and the radii, period and
    episode limit are the world's, as ``eval``'s flags.
    """
    if not isinstance(rules, Rules):
        rules = Rules.read(rules)
    world = {
        key: os.fspath(value) if key in ("map", "config") else value
        for key, value in {
            "map": map,
            "config": config,
            "emergency_radius": emergency_radius,
            "lost_radius": lost_radius,
            "object_period": object_period,
            "episode_limit": episode_limit,
        }.items()
        if value is not None
    }
    map_files = [os.fspath(path) for path in maps or ()]
    summary = _native.evaluate(
        rules.data, rules.name, json.dumps(world), map_files, generated, seed, steps, wiring
    )
    return json.loads(summary)
