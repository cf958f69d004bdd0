"""The learners with scikit-learn's conventions, on the multiplexers, and
multi-step through the environment protocol."""

from __future__ import annotations

from typing import List, Optional, Tuple

import numpy as np
import pytest

import lcs_robot
from lcs_robot._bits import unpack_rows


def mux_data(bits: int, n: int, random_state: int) -> Tuple[np.ndarray, np.ndarray]:
    """``n`` random inputs of the ``bits``-multiplexer and their answers."""
    inputs, labels = lcs_robot.Multiplexer(bits=bits, random_state=random_state).sample(n)
    return unpack_rows(inputs, bits), np.array(labels)


def test_parameters_follow_scikit_learn() -> None:
    est = lcs_robot.XCSClassifier(population=400, random_state=3)
    params = est.get_params()
    assert params == {
        "population": 400, "trials": est.trials, "reward": est.reward,
        "numeric": "i16f16", "params": None, "random_state": 3,
    }
    # clone, as sklearn.base.clone does it: a new estimator of the same parameters.
    twin = type(est)(**params)
    assert twin.get_params() == params
    assert est.set_params(trials=10, numeric="f32") is est and est.trials == 10
    with pytest.raises(ValueError, match="invalid parameter 'populaton'"):
        est.set_params(populaton=10)
    assert "XCSClassifier(population=400" in repr(est)
    with pytest.raises(lcs_robot.NotFittedError):
        est.predict(np.zeros((1, 6)))


def test_xcs_learns_the_six_multiplexer_and_is_deterministic() -> None:
    X, y = mux_data(6, 2000, random_state=1)
    fit = lambda: lcs_robot.XCSClassifier(population=400, trials=20_000, random_state=5).fit(X, y)
    a, b = fit(), fit()
    X_test, y_test = mux_data(6, 500, random_state=2)
    assert a.score(X_test, y_test) >= 0.99
    assert a.population_ == b.population_
    assert (a.predict(X_test) == b.predict(X_test)).all()
    # predict leaves the learner as it was.
    assert (a.predict(X_test) == a.predict(X_test)).all()
    assert a.learner_params_["max_population"] == 400
    assert a.stats_["explore_steps"] == 20_000
    other = lcs_robot.XCSClassifier(population=400, trials=20_000, random_state=6).fit(X, y)
    assert other.population_ != a.population_


def test_labels_of_any_kind_come_back_as_given() -> None:
    X, y = mux_data(6, 1000, random_state=1)
    names = np.where(y == 1, "yes", "no")
    est = lcs_robot.XCSClassifier(population=400, trials=20_000, random_state=1).fit(X, names)
    assert set(est.predict(X)) <= {"yes", "no"}
    assert est.score(X, names) >= 0.99


def test_xcs_scores_on_held_out_inputs_of_the_twenty_multiplexer() -> None:
    # 20,000 samples of 2^20 inputs: 2% of them, too few to memorise; the
    # held-out inputs are none of the training ones.
    X, y = mux_data(20, 26_000, random_state=11)
    packed = X @ (1 << np.arange(20))
    X_train, y_train = X[:20_000], y[:20_000]
    unseen = ~np.isin(packed[20_000:], packed[:20_000])
    X_test, y_test = X[20_000:][unseen], y[20_000:][unseen]
    assert len(y_test) > 5000
    est = lcs_robot.XCSClassifier(population=2000, trials=100_000, random_state=1).fit(X_train, y_train)
    assert est.score(X_test, y_test) >= 0.95


def test_the_strength_learner_learns_the_six_multiplexer() -> None:
    X, y = mux_data(6, 2000, random_state=1)
    est = lcs_robot.StrengthClassifier(population=400, trials=60_000, random_state=2).fit(X, y)
    X_test, y_test = mux_data(6, 500, random_state=3)
    assert est.score(X_test, y_test) >= 0.9
    assert {"condition", "action", "strength"} <= set(est.population_[0])


@pytest.mark.parametrize(
    "est, X, y, message",
    [
        (lcs_robot.XCSClassifier(), [[0, 2]], [0], "only 0 and 1"),
        (lcs_robot.XCSClassifier(), np.zeros((2, 40)), [0, 1], "40 features"),
        (lcs_robot.XCSClassifier(), [[0, 1]], [0, 1], "one label per sample"),
        (lcs_robot.XCSClassifier(), [[0, 1], [1, 0]], [1, 1], "at least 2"),
        (lcs_robot.XCSClassifier(population=123), [[0, 1], [1, 0]], [0, 1], "population size 123"),
        (lcs_robot.XCSClassifier(numeric="i8"), [[0, 1], [1, 0]], [0, 1], "numeric"),
        (lcs_robot.XCSClassifier(params={"beta": 5.0}), [[0, 1], [1, 0]], [0, 1], "beta must be"),
        (lcs_robot.XCSClassifier(params={"bta": 0.1}), [[0, 1], [1, 0]], [0, 1], "unexpected keyword"),
        (lcs_robot.XCSClassifier(random_state=-1), [[0, 1], [1, 0]], [0, 1], "random_state"),
        (lcs_robot.StrengthClassifier(), [[0, 1], [1, 0], [1, 1]], [0, 1, 2], "2, 4, 8"),
        (lcs_robot.StrengthClassifier(params={"bid_tax": 3.0}), [[0, 1], [1, 0]], [0, 1], "bid_tax 3: must be"),
    ],
)
def test_bad_data_and_parameters_are_refused(est, X, y, message) -> None:
    with pytest.raises((ValueError, TypeError), match=message):
        est.fit(X, y)


def test_xcs_finds_the_food_in_woods1_through_the_protocol() -> None:
    env = lcs_robot.Woods(random_state=1)
    est = lcs_robot.XCSClassifier(population=400, random_state=1, params={"gamma": 0.71, "exploit_updates": True})
    est.fit_env(env, episodes=3000)
    steps = [lcs_robot.run_episode(est, env, explore=False)[0] for _ in range(500)]
    # Optimal is 1.6875 steps; an untrained learner takes about 27.
    assert env.optimal_steps <= np.mean(steps) <= 2.5


class Corridor:
    """A user's environment: cells 0..length-1 in a row, the food at the
    right end; action 1 steps right, 0 left; the observation is the cell in
    binary. It follows the protocol and nothing else."""

    def __init__(self, length: int = 6, seed: int = 0) -> None:
        self.length = length
        self.n_inputs = 3
        self.n_actions = 2
        self.max_steps = 30
        self.rng = np.random.default_rng(seed)
        self.at = 0

    def observe(self) -> List[int]:
        return [(self.at >> i) & 1 for i in range(self.n_inputs)]

    def reset(self) -> List[int]:
        self.at = int(self.rng.integers(0, self.length - 1))
        return self.observe()

    def step(self, action: int) -> Tuple[List[int], Optional[float], bool]:
        self.at = min(max(self.at + (1 if action == 1 else -1), 0), self.length - 1)
        done = self.at == self.length - 1
        return self.observe(), (100.0 if done else None), done


@pytest.mark.parametrize("make", [
    lambda: lcs_robot.XCSClassifier(population=400, reward=100.0, random_state=2, params={"exploit_updates": True}),
    lambda: lcs_robot.StrengthClassifier(population=400, random_state=2),
])
def test_a_python_environment_is_learned_through_the_protocol(make) -> None:
    env = Corridor()
    assert isinstance(env, lcs_robot.Environment)
    est = make().fit_env(env, episodes=2000)
    steps = []
    for _ in range(200):
        taken, reward, done = lcs_robot.run_episode(est, env, explore=False)
        steps.append(taken if done else env.max_steps)
    # From a random start the food is 2.5 steps away on average; a random
    # walk takes far longer (and is often cut at 30).
    assert np.mean(steps) <= 4.0


def test_environments_refuse_bad_actions_and_sizes(tmp_path) -> None:
    with pytest.raises(ValueError, match="7 is not a multiplexer size"):
        lcs_robot.Multiplexer(bits=7)
    env = lcs_robot.Multiplexer(bits=6)
    env.reset()
    with pytest.raises(ValueError, match="action 2"):
        env.step(2)
    bad = tmp_path / "maze.txt"
    bad.write_text("OOO\nO.O\nOOO\n")
    with pytest.raises(ValueError, match="maze.txt"):
        lcs_robot.Woods(map=str(bad))
    with pytest.raises(FileNotFoundError):
        lcs_robot.Woods(map=str(tmp_path / "none.txt"))
