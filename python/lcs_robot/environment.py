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

from typing import Optional, Protocol, Sequence, Tuple, runtime_checkable

from ._native import Multiplexer, Woods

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


__all__ = ["Environment", "Multiplexer", "Observation", "StepResult", "Woods"]
