"""lcs-robot: learning classifier systems from the Rust engine of this
repository, run in this process (no subprocess, no bundled binary).

- :class:`XCSClassifier` and :class:`StrengthClassifier`: the learners with
  scikit-learn's estimator conventions, for single-step data (``fit``,
  ``predict``, ``score``) and multi-step environments (``fit_env``,
  :func:`run_episode`; the protocol: :mod:`lcs_robot.environment`);
- :class:`Multiplexer` and :class:`Woods`: the benchmarks;
- :func:`train`, :func:`evaluate` and :class:`Rules`: the paper's robot,
  with the command line's figures for the same settings and seed.

``docs/python.md`` in the repository says more.
"""

from .environment import Environment, Multiplexer, Woods
from .estimators import NotFittedError, StrengthClassifier, XCSClassifier, run_episode
from .robot import CURVE_DTYPE, Rules, TrainResult, evaluate, trace_table, train, train_defaults

__all__ = [
    "CURVE_DTYPE",
    "Environment",
    "Multiplexer",
    "NotFittedError",
    "Rules",
    "StrengthClassifier",
    "TrainResult",
    "Woods",
    "XCSClassifier",
    "evaluate",
    "run_episode",
    "trace_table",
    "train",
    "train_defaults",
]
