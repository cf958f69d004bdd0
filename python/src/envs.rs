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

/// Which benchmark a [`Benchmark`] runs.
enum Kind {
    Mux(MuxTask, Mux),
    Woods(WoodsTask<Maze>),
}

/// A benchmark of `host_sim::env` behind the environment protocol: made by
/// [`Benchmark::multiplexer`] or [`Benchmark::woods`]; the Python classes
/// `Multiplexer` and `Woods` wrap it. Its draws come from `random_state`.
#[pyclass(module = "lcs_robot._native")]
pub(crate) struct Benchmark {
    kind: Kind,
    rng: Xoshiro128,
    reward: f32,
}

/// The task of `kind`, as any environment.
fn task_of(kind: &mut Kind) -> &mut dyn Environment {
    match kind {
        Kind::Mux(task, _) => task,
        Kind::Woods(task) => task,
    }
}

impl Benchmark {
    fn task(&mut self) -> &mut dyn Environment {
        task_of(&mut self.kind)
    }
}

#[pymethods]
impl Benchmark {
    /// Wilson's k-multiplexer (3, 6, 11 or 20 bits), single-step: each
    /// trial one random input, action 0 or 1, `reward` for the bit the
    /// address selects and 0 otherwise, then done.
    #[staticmethod]
    #[pyo3(signature = (bits=6, reward=XCS_MUX_REWARD, random_state=0))]
    fn multiplexer(bits: u8, reward: f32, random_state: u64) -> PyResult<Self> {
        let mux = Mux::new(bits).map_err(value_error)?;
        Ok(Self {
            kind: Kind::Mux(MuxTask::new(mux), mux),
            rng: Xoshiro128::from_u64(random_state),
            reward,
        })
    }

    /// One of Wilson's woods, multi-step: each trial starts on a random
    /// empty cell; the eight actions move N, NE, E, ... (clockwise);
    /// reaching food pays `reward` and ends the trial; other steps give no
    /// verdict (`None`). `map` is a map file (default: the built-in Woods1),
    /// `rocks` and `foods` its letters; a trial is cut after `step_limit`
    /// steps, and a map with a cell farther from food is refused.
    #[staticmethod]
    #[pyo3(signature = (map=None, rocks="O", foods="F", step_limit=STEP_LIMIT, reward=MAZE_REWARD, random_state=0))]
    fn woods(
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
            kind: Kind::Woods(WoodsTask::with_step_limit(maze, step_limit)),
            rng: Xoshiro128::from_u64(random_state),
            reward,
        })
    }

    /// Observation bits.
    #[getter]
    fn n_inputs(&mut self) -> u8 {
        self.task().condition_bits()
    }

    /// Actions: 0 to `n_actions - 1`.
    #[getter]
    fn n_actions(&mut self) -> u32 {
        1 << self.task().action_bits()
    }

    /// Steps a trial takes at most.
    #[getter]
    fn max_steps(&mut self) -> u32 {
        self.task().max_steps()
    }

    /// Starts a trial; returns its first observation.
    fn reset(&mut self) -> Observation {
        let task = task_of(&mut self.kind);
        task.reset(&mut self.rng);
        observation(task.sense())
    }

    /// Carries out `action`: the observation after it, the reward, done.
    fn step(&mut self, action: u32) -> PyResult<(Observation, Option<f32>, bool)> {
        let reward = self.reward;
        step(self.task(), action, reward)
    }

    /// The multiplexer's: `n` inputs drawn uniformly (from this
    /// environment's stream), as ints (bit `i` is input bit `i`), and the
    /// right answer to each.
    fn sample(&mut self, n: usize) -> PyResult<(Vec<u32>, Vec<u32>)> {
        let Kind::Mux(_, mux) = &self.kind else {
            return Err(value_error("only the multiplexer draws samples"));
        };
        let mux = *mux;
        Ok((0..n)
            .map(|_| {
                let input = mux.random_input(&mut self.rng);
                (input.bits(), u32::from(mux.answer(input)))
            })
            .unzip())
    }

    /// The woods': the mean fewest steps to food over the starting cells.
    #[getter]
    fn optimal_steps(&self) -> Option<f64> {
        match &self.kind {
            Kind::Woods(task) => Some(task.maze().optimal_steps()),
            Kind::Mux(..) => None,
        }
    }
}
