"""The environment protocol the learners run multi-step problems through,
and the benchmarks that follow it.

An environment is any object with:

- ``n_inputs`` (int): the bits of an observation, 1 to 32;
- ``n_actions`` (int): actions are ``0 .. n_actions - 1``;
- ``reset() -> observation``: starts a problem (a trial, an episode);
- ``step(action) -> (observation, reward, done)``: carries out ``action``;
  ``reward`` is a float, or ``None`` for a step that gives no verdict (the
  strength learner's bucket brigade then carries the credit back; XCS reads
  it as 0); ``done`` ends the problem;
- optionally ``max_steps`` (int): the steps a problem may take before it
  is cut short (else pass ``max_steps`` to the runner).

An observation is a sequence of ``n_inputs`` values, each 0 or 1 (a list,
a tuple or a NumPy array), value ``i`` the learner's input bit ``i``.

:class:`Multiplexer` and :class:`Woods` are ``host_sim::env``'s multiplexer
and woods, in Rust, behind this protocol.
"""

from __future__ import annotations

import os
from typing import List, Optional, Protocol, Sequence, Tuple, Union, runtime_checkable

from . import _native

Observation = Sequence[int]
"""A sequence of 0/1 values, one per input bit."""

StepResult = Tuple[Observation, Optional[float], bool]
"""What ``step`` returns: the next observation, the reward (``None``: no verdict), done."""


@runtime_checkable
class Environment(Protocol):
    """What a learner needs of a multi-step problem (see the module's docs)."""

    n_inputs: int
    n_actions: int

    def reset(self) -> Observation:
        """Starts a problem and returns its first observation."""
        ...

    def step(self, action: int) -> StepResult:
        """Carries out ``action``: the next observation, the reward, whether it is done."""
        ...


class _Benchmark:
    """A benchmark of ``host_sim::env`` (in Rust) behind the protocol."""

    _native: "_native.Benchmark"

    @property
    def n_inputs(self) -> int:
        """Observation bits."""
        return self._native.n_inputs

    @property
    def n_actions(self) -> int:
        """Actions: ``0 .. n_actions - 1``."""
        return self._native.n_actions

    @property
    def max_steps(self) -> int:
        """Steps a problem takes at most."""
        return self._native.max_steps

    def reset(self) -> List[int]:
        """Starts a problem; returns its first observation."""
        return self._native.reset()

    def step(self, action: int) -> StepResult:
        """Carries out ``action`` (``ValueError`` if it is not one)."""
        return self._native.step(action)


class Multiplexer(_Benchmark):
    """Wilson's k-multiplexer (``bits`` 3, 6, 11 or 20), single-step: each
    problem one random input, action 0 or 1, ``reward`` for the data bit
    the address bits select and 0 otherwise, then done. The inputs come
    from ``random_state``."""

    def __init__(self, bits: int = 6, reward: float = 1000.0, random_state: int = 0) -> None:
        self._native = _native.Benchmark.multiplexer(bits, reward, random_state)

    def sample(self, n: int) -> Tuple[List[int], List[int]]:
        """``n`` inputs drawn uniformly, each an int (bit ``i`` is input
        bit ``i``; ``lcs_robot._bits.unpack_rows`` makes them rows), and the
        right answer to each."""
        return self._native.sample(n)


class Woods(_Benchmark):
    """One of Wilson's woods, multi-step: a problem starts on a random
    empty cell; the eight actions move N, NE, E, ... (clockwise); food pays
    ``reward`` and ends it; other steps give no verdict (``None``). ``map``
    is a map file (default: the built-in Woods1), ``rocks`` and ``foods``
    its letters; a problem is cut after ``step_limit`` steps, and a map
    with a cell farther from food is refused (``ValueError``)."""

    def __init__(
        self,
        map: Optional[Union[str, "os.PathLike[str]"]] = None,
        rocks: str = "O",
        foods: str = "F",
        step_limit: int = 50,
        reward: float = 1000.0,
        random_state: int = 0,
    ) -> None:
        path = None if map is None else os.fspath(map)
        self._native = _native.Benchmark.woods(path, rocks, foods, step_limit, reward, random_state)

    @property
    def optimal_steps(self) -> float:
        """The mean fewest steps to food over the starting cells."""
        return self._native.optimal_steps


__all__ = ["Environment", "Multiplexer", "Observation", "StepResult", "Woods"]
