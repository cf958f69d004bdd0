"""Type hints of the native module (Rust, PyO3): what ``lcs_robot`` calls.
The pure-Python modules wrap it; use those."""

from typing import List, Optional, Tuple

Observation = List[int]
StepResult = Tuple[Observation, Optional[float], bool]

class Learner:
    """XCS (``kind="xcs"``) or the strength-based learner (``kind="strength"``)."""

    def __init__(
        self,
        kind: str,
        width: int,
        actions: int,
        numeric_name: str,
        population: int,
        reward: float,
        params: str,
        seed: int,
    ) -> None: ...
    def fit(self, inputs: List[int], labels: List[int], trials: int, reward: float, seed: int) -> None: ...
    def predict(self, inputs: List[int]) -> List[int]: ...
    def decide(self, input: int, explore: bool) -> int: ...
    def reward(self, reward: Optional[float], done: bool) -> None: ...
    def end_problem(self) -> None: ...
    def population(self) -> str: ...
    def stats(self) -> str: ...
    def params(self) -> str: ...

class Multiplexer:
    """Wilson's k-multiplexer (3, 6, 11 or 20 bits), single-step."""

    n_inputs: int
    n_actions: int
    max_steps: int
    def __init__(self, bits: int = 6, reward: float = 1000.0, random_state: int = 0) -> None: ...
    def reset(self) -> Observation: ...
    def step(self, action: int) -> StepResult: ...
    def sample(self, n: int) -> Tuple[List[int], List[int]]: ...

class Woods:
    """One of Wilson's woods (default Woods1), multi-step."""

    n_inputs: int
    n_actions: int
    max_steps: int
    optimal_steps: float
    def __init__(
        self,
        map: Optional[str] = None,
        rocks: str = "O",
        foods: str = "F",
        step_limit: int = 50,
        reward: float = 1000.0,
        random_state: int = 0,
    ) -> None: ...
    def reset(self) -> Observation: ...
    def step(self, action: int) -> StepResult: ...

def train(
    options: str, seed: int, numeric_name: str, trace: bool, out: Optional[str], force: bool
) -> Tuple[str, bytes, List[Tuple[str, int, float, float]], Optional[List[str]], List[str]]: ...
def train_defaults() -> str: ...
def trace_header() -> str: ...
def evaluate(
    rules: bytes,
    name: str,
    world: str,
    maps: List[str],
    generated: Optional[int],
    seed: Optional[int],
    steps: Optional[int],
    wiring_name: Optional[str],
) -> str: ...
def read_rules(path: str) -> bytes: ...
def write_rules(path: str, rules: bytes, force: bool) -> Optional[str]: ...
def show_json(rules: bytes, name: str) -> str: ...
def show_text(rules: bytes, name: str) -> str: ...
