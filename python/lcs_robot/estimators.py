"""The engine's learners with scikit-learn's estimator conventions:
``fit(X, y)``, ``predict``, ``score``, ``get_params`` / ``set_params`` and
``random_state``, duck-typed (scikit-learn need not be installed; with it,
``sklearn.base.clone`` and its model selection take them as they are).

Single-step data (binary features, any labels) are fitted in Rust: each
trial draws a sample uniformly from the training set, the learner explores
an action and is paid ``reward`` when it is the sample's label, 0 when not.
Multi-step problems run through an environment (:mod:`lcs_robot.environment`)
with :meth:`fit_env` and :func:`run_episode`.
"""

from __future__ import annotations

import inspect
import json
import secrets
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _native
from ._bits import binary_matrix, pack, pack_rows
from .environment import Environment


class NotFittedError(ValueError, AttributeError):
    """An estimator used before ``fit`` (scikit-learn's exception of the same name)."""


def _seed(random_state: Optional[int]) -> int:
    """The engine's seed: ``random_state`` itself, or fresh entropy for ``None``."""
    if random_state is None:
        return secrets.randbits(64)
    if isinstance(random_state, bool) or not isinstance(random_state, (int, np.integer)):
        raise ValueError(f"random_state {random_state!r}: an int from 0 to 2**64 - 1, or None")
    if not 0 <= int(random_state) < 2**64:
        raise ValueError(f"random_state {random_state}: must be from 0 to 2**64 - 1")
    return int(random_state)


class _ClassifierSystem:
    """What both learners share; the subclasses name the learner (``_kind``)
    and its defaults of ``population`` and ``reward`` (``_defaults``)."""

    _kind = ""
    _defaults: Dict[str, Any] = {}

    def __init__(
        self,
        population: Optional[int] = None,
        trials: int = 100_000,
        reward: Optional[float] = None,
        numeric: str = "i16f16",
        params: Optional[Dict[str, Any]] = None,
        random_state: Optional[int] = None,
    ) -> None:
        self.population = population
        self.trials = trials
        self.reward = reward
        self.numeric = numeric
        self.params = params
        self.random_state = random_state

    def _setting(self, name: str) -> Any:
        """A parameter's value, the learner's default for ``None``."""
        value = getattr(self, name)
        return self._defaults[name] if value is None else value

    def get_params(self, deep: bool = True) -> Dict[str, Any]:
        """The constructor's parameters and their values (scikit-learn's convention)."""
        names = inspect.signature(type(self).__init__).parameters
        return {name: getattr(self, name) for name in names if name != "self"}

    def set_params(self, **params: Any) -> "_ClassifierSystem":
        """Sets constructor parameters by name; ``ValueError`` for an unknown one."""
        valid = self.get_params()
        for name, value in params.items():
            if name not in valid:
                raise ValueError(
                    f"invalid parameter {name!r} for {type(self).__name__}; the parameters are {sorted(valid)}"
                )
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def _new_learner(self, n_inputs: int, n_actions: int) -> Tuple[Any, int]:
        seed = _seed(self.random_state)
        learner = _native.Learner(
            self._kind,
            n_inputs,
            n_actions,
            self.numeric,
            self._setting("population"),
            float(self._setting("reward")),
            json.dumps(self.params or {}),
            seed,
        )
        return learner, seed

    def _fitted(self) -> Any:
        learner = getattr(self, "_learner", None)
        if learner is None:
            raise NotFittedError(f"this {type(self).__name__} is not fitted yet: call fit or fit_env first")
        return learner

    def fit(self, X: Any, y: Any) -> "_ClassifierSystem":
        """Learns ``trials`` single-step problems drawn from the samples
        ``X`` (binary features, 1 to 32 columns) and labels ``y``."""
        X = binary_matrix(X)
        y = np.asarray(y)
        if y.ndim != 1 or len(y) != len(X):
            raise ValueError(f"y must be 1-D with one label per sample: {y.shape} for {len(X)} samples")
        classes, labels = np.unique(y, return_inverse=True)
        self._check_classes(len(classes))
        learner, seed = self._new_learner(X.shape[1], len(classes))
        reward = float(self._setting("reward"))
        learner.fit(pack_rows(X), labels.tolist(), int(self.trials), reward, seed)
        self._learner = learner
        self.classes_ = classes
        self.n_features_in_ = X.shape[1]
        return self

    def _check_classes(self, n_classes: int) -> None:
        if n_classes < 2:
            raise ValueError(f"y holds {n_classes} class: a classifier needs at least 2")

    def predict(self, X: Any) -> np.ndarray:
        """The fitted learner's answer for each row of ``X``, frozen: the
        learner is not changed, so the same ``X`` gets the same answers."""
        learner = self._fitted()
        X = binary_matrix(X)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"X has {X.shape[1]} features; the learner was fitted on {self.n_features_in_}")
        actions = np.asarray(learner.predict(pack_rows(X)), dtype=np.intp)
        return self.classes_[actions]

    def score(self, X: Any, y: Any) -> float:
        """The share of rows of ``X`` whose prediction is their label in ``y``."""
        return float(np.mean(self.predict(X) == np.asarray(y)))

    def fit_env(self, env: Environment, episodes: int, max_steps: Optional[int] = None) -> "_ClassifierSystem":
        """Learns from ``episodes`` explore episodes of ``env`` (see
        :mod:`lcs_robot.environment`), starting from an empty learner."""
        self._learner, _ = self._new_learner(int(env.n_inputs), int(env.n_actions))
        self.n_features_in_ = int(env.n_inputs)
        for _ in range(episodes):
            run_episode(self, env, explore=True, max_steps=max_steps)
        return self

    @property
    def population_(self) -> List[Dict[str, Any]]:
        """The fitted population, one dict a (macro-)classifier."""
        return json.loads(self._fitted().population())

    @property
    def stats_(self) -> Dict[str, Any]:
        """The fitted learner's counters (covers, GA runs, ...)."""
        return json.loads(self._fitted().stats())

    @property
    def learner_params_(self) -> Dict[str, Any]:
        """Every parameter the fitted learner runs: its defaults and ``params``."""
        return json.loads(self._fitted().params())


class XCSClassifier(_ClassifierSystem):
    """Wilson's XCS (``lcs_nostd::xcs::Xcs``): accuracy-based fitness, a
    niche GA, subsumption.

    Parameters
    ----------
    population:
        XCS's bound ``N`` in micro-classifiers, and its slots: one of 64,
        128, 256, 400, 800, 1600, 2000 (the sizes the engine is built for);
        ``None``: 2000.
    trials:
        Explore trials ``fit`` runs, each one sample drawn from ``X``.
    reward:
        Paid for a right answer (``eps0`` is 1% of it); ``None``: 1000.
    numeric:
        The strength type: ``"i16f16"``, ``"i20f12"``, ``"f32"`` or ``"f64"``,
        as the command line's ``--numeric``.
    params:
        Overrides of the parameters, by their names in
        ``lcs_nostd::xcs::XcsParams`` (``beta``, ``p_hash``, ``mutation``,
        ...; ``learner_params_`` lists them all). The defaults are
        ``host-sim mux``'s: Butz and Wilson's values with XCSF's ways
        (``"mutation": "SelfAdaptive"``, ``"error_first": True``,
        ``"exploit_updates": True``; ``"Fixed"``, ``False``, ``False`` give
        Butz and Wilson's pseudo-code).
    random_state:
        The seed (same seed, same data: the same population and answers);
        ``None`` draws a fresh one.
    """

    _kind = "xcs"
    _defaults = {"population": 2000, "reward": 1000.0}


class StrengthClassifier(_ClassifierSystem):
    """The strength-based classifier system (``lcs_nostd::ClassifierSystem``):
    bids, a bucket brigade and a genetic algorithm.

    Parameters are :class:`XCSClassifier`'s; ``params`` overrides the
    engine's ``Params`` by name (``bid_coefficient``, ``life_tax``, ...), and
    ``population`` is the number of classifiers (``None``: 800; ``reward``
    ``None``: 100). Its actions are bit strings,
    so the number of classes must be a power of two (2, 4, 8, ...).
    """

    _kind = "strength"
    _defaults = {"population": 800, "reward": 100.0}

    def _check_classes(self, n_classes: int) -> None:
        super()._check_classes(n_classes)
        if n_classes & (n_classes - 1):
            raise ValueError(
                f"y holds {n_classes} classes: the strength learner's actions are bit strings, "
                "so it takes 2, 4, 8, ... classes"
            )


def run_episode(
    estimator: _ClassifierSystem,
    env: Environment,
    explore: bool = True,
    max_steps: Optional[int] = None,
) -> Tuple[int, float, bool]:
    """Runs one problem of ``env`` with ``estimator``'s learner (fitted, or
    made by :meth:`~_ClassifierSystem.fit_env`): an explore episode learns,
    an exploit one takes the best action at every step (XCS's exploit steps
    update its predictions unless ``params={"exploit_updates": False}``).

    Returns the steps taken, the rewards summed, and whether it ended done
    (``False``: cut short after ``max_steps``, by default ``env.max_steps``).
    """
    learner = estimator._fitted()
    limit = max_steps if max_steps is not None else getattr(env, "max_steps", None)
    if limit is None:
        raise ValueError("the environment has no max_steps: pass max_steps")
    observation = env.reset()
    steps, total, done = 0, 0.0, False
    while steps < limit and not done:
        steps += 1
        action = learner.decide(pack(observation), explore)
        observation, reward, done = env.step(action)
        learner.reward(None if reward is None else float(reward), bool(done))
        total += reward or 0.0
    learner.end_problem()
    return steps, total, done
