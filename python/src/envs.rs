//! The benchmarks of `host_sim::env` as Python environments: the
//! multiplexer and Wilson's woods, each with the package's environment
//! protocol (`reset() -> observation`, `step(action) -> (observation,
//! reward, done)`, `n_inputs`, `n_actions`, `max_steps`).

use crate::errors::value_error;
use host_sim::env::mux::{Multiplexer as Mux, MuxTask};
use host_sim::env::woods::{Maze, WoodsTask, STEP_LIMIT, WOODS1};
use host_sim::env::{Environment, Feedback};
use host_sim::train::trials::defaults::{MAZE_REWARD, XCS_MUX_REWARD};
use lcs_nostd::{Message, Xoshiro128};
use pyo3::prelude::*;

/// An observation: the message's bits, bit 0 first.
type Observation = Vec<u8>;

fn observation(message: Message) -> Observation {
    (0..message.len()).map(|i| message.bit(i).into()).collect()
}

/// One step of `task` taking `action`: the observation after it, the
/// reward (`reward` when the task pays, 0 when it says wrong, `None` when
/// it gives no verdict) and whether the trial is over.
fn step(
    task: &mut dyn Environment,
    action: u32,
    reward: f32,
) -> PyResult<(Observation, Option<f32>, bool)> {
    let actions = 1u32 << task.action_bits();
    if action >= actions {
        return Err(value_error(format!(
            "action {action}: the environment has {actions} actions, 0 to {}",
            actions - 1
        )));
    }
    let message = Message::new(action, task.action_bits()).map_err(value_error)?;
    let Feedback { reward: paid, done } = task.execute(message);
    let paid = paid.map(|right| if right { reward } else { 0.0 });
    Ok((observation(task.sense()), paid, done))
}

/// Wilson's k-multiplexer (3, 6, 11 or 20 bits), single-step: each trial
/// one random input, action 0 or 1, `reward` for the bit the address
/// selects and 0 otherwise, then done. Inputs are drawn from `random_state`.
#[pyclass(module = "lcs_robot._native")]
pub(crate) struct Multiplexer {
    task: MuxTask,
    mux: Mux,
    rng: Xoshiro128,
    reward: f32,
}

#[pymethods]
impl Multiplexer {
    #[new]
    #[pyo3(signature = (bits=6, reward=XCS_MUX_REWARD, random_state=0))]
    fn new(bits: u8, reward: f32, random_state: u64) -> PyResult<Self> {
        let mux = Mux::new(bits).map_err(value_error)?;
        Ok(Self {
            task: MuxTask::new(mux),
            mux,
            rng: Xoshiro128::from_u64(random_state),
            reward,
        })
    }

    /// Observation bits.
    #[getter]
    fn n_inputs(&self) -> u8 {
        self.task.condition_bits()
    }

    /// Actions: 0 and 1.
    #[getter]
    fn n_actions(&self) -> u32 {
        1 << self.task.action_bits()
    }

    /// Steps a trial takes at most: 1.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.task.max_steps()
    }

    /// Starts a trial: a new random input, returned.
    fn reset(&mut self) -> Observation {
        self.task.reset(&mut self.rng);
        observation(self.task.sense())
    }

    /// Answers the trial's input with `action`.
    fn step(&mut self, action: u32) -> PyResult<(Observation, Option<f32>, bool)> {
        step(&mut self.task, action, self.reward)
    }

    /// `n` inputs drawn uniformly (from this environment's stream), as
    /// ints (bit `i` is input bit `i`), and the right answer to each.
    fn sample(&mut self, n: usize) -> (Vec<u32>, Vec<u32>) {
        (0..n)
            .map(|_| {
                let input = self.mux.random_input(&mut self.rng);
                (input.bits(), u32::from(self.mux.answer(input)))
            })
            .unzip()
    }
}

/// One of Wilson's woods, multi-step: each trial starts on a random empty
/// cell; the eight actions move N, NE, E, ... (clockwise); reaching food
/// pays `reward` and ends the trial; other steps give no verdict (`None`).
/// `map` is a map file (default: the built-in Woods1), `rocks` and `foods`
/// its letters; a trial is cut after `step_limit` steps, and a map with a
/// cell farther from food is refused.
#[pyclass(module = "lcs_robot._native")]
pub(crate) struct Woods {
    task: WoodsTask<Maze>,
    rng: Xoshiro128,
    reward: f32,
}

#[pymethods]
impl Woods {
    #[new]
    #[pyo3(signature = (map=None, rocks="O", foods="F", step_limit=STEP_LIMIT, reward=MAZE_REWARD, random_state=0))]
    fn new(
        map: Option<std::path::PathBuf>,
        rocks: &str,
        foods: &str,
        step_limit: u32,
        reward: f32,
        random_state: u64,
    ) -> PyResult<Self> {
        let text = match &map {
            None => WOODS1.to_string(),
            Some(path) => std::fs::read_to_string(path).map_err(|e| {
                PyErr::from(std::io::Error::new(
                    e.kind(),
                    format!("cannot read {}: {e}", path.display()),
                ))
            })?,
        };
        let name = map.map_or_else(|| "woods1".into(), |p| p.display().to_string());
        let maze =
            Maze::parse(&text, rocks, foods).map_err(|e| value_error(format!("{name}: {e}")))?;
        maze.check_step_limit(step_limit)
            .map_err(|e| value_error(format!("{name}: {e}")))?;
        Ok(Self {
            task: WoodsTask::with_step_limit(maze, step_limit),
            rng: Xoshiro128::from_u64(random_state),
            reward,
        })
    }

    /// Observation bits: two per neighbouring cell, eight neighbours.
    #[getter]
    fn n_inputs(&self) -> u8 {
        self.task.condition_bits()
    }

    /// Actions: the eight directions.
    #[getter]
    fn n_actions(&self) -> u32 {
        1 << self.task.action_bits()
    }

    /// Steps a trial takes at most.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.task.max_steps()
    }

    /// The mean fewest steps to food over the starting cells.
    #[getter]
    fn optimal_steps(&self) -> f64 {
        self.task.maze().optimal_steps()
    }

    /// Starts a trial on a random empty cell; returns what it senses.
    fn reset(&mut self) -> Observation {
        self.task.reset(&mut self.rng);
        observation(self.task.sense())
    }

    /// Moves in direction `action` (0 N, then clockwise).
    fn step(&mut self, action: u32) -> PyResult<(Observation, Option<f32>, bool)> {
        step(&mut self.task, action, self.reward)
    }
}
