//! The engine's two learners behind one Python class, [`Learner`]: Wilson's
//! XCS (`lcs_nostd::xcs::Xcs`) and the strength-based classifier system
//! (`lcs_nostd::ClassifierSystem`), for any strength type and population
//! size the host is compiled for. Single-step data are fitted here, in Rust;
//! multi-step problems are driven from Python, a decision and a reward at a
//! time (`decide`, `reward`, `end_problem`).

use crate::errors::value_error;
use crate::settings::{check_params, numeric, overlaid};
use host_sim::train::trials::{mux_params, xcs_mux_params};
use host_sim::{with_capacity, with_numeric};
use lcs_nostd::xcs::{Xcs, XcsParams};
use lcs_nostd::{ClassifierSystem, Message, Mode, Shape, Strength, Xoshiro128};
use pyo3::prelude::*;
use serde_json::{json, Value};

/// What both learners do, with their types erased.
trait Learn: Send + Sync {
    /// The action for `input`; an explore decision learns from its reward.
    fn decide(&mut self, input: Message, explore: bool) -> Result<u32, String>;
    /// Pays the last decision (`None`: no verdict this step); `done` ends the problem.
    fn reward(&mut self, reward: Option<f32>, done: bool) -> Result<(), String>;
    /// Forgets the problem under way (a trial's end, done or cut short).
    fn end_problem(&mut self);
    /// The answer to `input` of the learner frozen, nothing learned.
    fn answer(&mut self, input: Message) -> Result<u32, String>;
    /// A copy, for answers that leave this learner as it is.
    fn copy(&self) -> Box<dyn Learn>;
    /// The population, one JSON object a (macro-)classifier.
    fn population(&self, width: u8) -> Value;
    /// The counters.
    fn stats(&self) -> Value;
}

impl<S: Strength + Send + Sync, const N: usize> Learn for Xcs<S, N> {
    fn decide(&mut self, input: Message, explore: bool) -> Result<u32, String> {
        let decision = Xcs::decide(self, input, explore).map_err(|e| e.to_string())?;
        Ok(decision.action.into())
    }

    fn reward(&mut self, reward: Option<f32>, done: bool) -> Result<(), String> {
        // XCS reads no verdict as nothing earned, as the trial loops do.
        let paid = S::from_f32(reward.unwrap_or(0.0));
        Xcs::reward(self, paid, done).map_err(|e| e.to_string())
    }

    fn end_problem(&mut self) {
        Xcs::end_problem(self);
    }

    fn answer(&mut self, input: Message) -> Result<u32, String> {
        let decision = Xcs::answer(self, input).map_err(|e| e.to_string())?;
        Ok(decision.action.into())
    }

    fn copy(&self) -> Box<dyn Learn> {
        Box::new(self.clone())
    }

    fn population(&self, width: u8) -> Value {
        self.classifiers()
            .iter()
            .map(|c| {
                let c = c.to_f32();
                json!({
                    "condition": c.condition.with_len(width).to_string(),
                    "action": c.action, "prediction": c.prediction, "error": c.error,
                    "fitness": c.fitness, "numerosity": c.numerosity, "experience": c.experience,
                })
            })
            .collect()
    }

    fn stats(&self) -> Value {
        json!(Xcs::stats(self))
    }
}

/// The strength-based classifier system and the width of its actions.
#[derive(Clone)]
struct Strengths<S: Strength, const N: usize> {
    lcs: ClassifierSystem<S, N>,
    action_bits: u8,
}

impl<S: Strength + Send + Sync, const N: usize> Learn for Strengths<S, N> {
    fn decide(&mut self, input: Message, explore: bool) -> Result<u32, String> {
        let mode = if explore {
            Mode::Explore
        } else {
            Mode::Exploit
        };
        let decision = self.lcs.step(&[input], mode).map_err(|e| e.to_string())?;
        Ok(decision.action.bits())
    }

    fn reward(&mut self, reward: Option<f32>, _done: bool) -> Result<(), String> {
        // No verdict pays nothing: the bucket brigade carries the credit.
        if let Some(reward) = reward {
            self.lcs.reward(S::from_f32(reward));
        }
        Ok(())
    }

    fn end_problem(&mut self) {
        self.lcs.end_episode();
    }

    fn answer(&mut self, input: Message) -> Result<u32, String> {
        let action = Learn::decide(self, input, false)?;
        self.lcs.end_episode();
        Ok(action)
    }

    fn copy(&self) -> Box<dyn Learn> {
        Box::new(self.clone())
    }

    fn population(&self, width: u8) -> Value {
        self.lcs
            .classifiers()
            .iter()
            .map(|c| {
                json!({
                    "condition": c.conditions[0].with_len(width).to_string(),
                    "action": c.action.with_len(self.action_bits).to_string(),
                    "strength": c.strength.to_f32(),
                })
            })
            .collect()
    }

    fn stats(&self) -> Value {
        json!(self.lcs.stats())
    }
}

/// The bits an action index below `actions` takes (at least 1).
fn action_bits(actions: u32) -> u8 {
    (u32::BITS - actions.saturating_sub(1).leading_zeros()).max(1) as u8
}

/// A stream for drawing training samples, apart from the learner's own.
fn sample_rng(seed: u64) -> Xoshiro128 {
    Xoshiro128::from_u64(seed ^ 0x5A3B_1E5D_A7A0_0001)
}

/// A classifier system learner: XCS (`kind="xcs"`) or the strength-based
/// one (`kind="strength"`), on inputs of `width` bits (1 to 32) choosing
/// among `actions` actions, of strength type `numeric`, with room for
/// `population` classifiers, seeded by `seed`. `params` (a JSON object)
/// overrides the learner's defaults field by field: `host-sim mux`'s XCS
/// parameters (`xcs_mux_params`: Butz and Wilson's values, XCSF's ways,
/// `eps0` 1% of `reward` and `max_population` `population`), or the
/// multiplexer's parameters of the strength learner.
#[pyclass(module = "lcs_robot._native")]
pub(crate) struct Learner {
    inner: Box<dyn Learn>,
    width: u8,
    actions: u32,
    params: Value,
}

impl Learner {
    fn message(&self, input: u32) -> PyResult<Message> {
        if self.width < 32 && input >> self.width != 0 {
            return Err(value_error(format!(
                "input {input:#b} has bits beyond the learner's {} inputs",
                self.width
            )));
        }
        Message::new(input, self.width).map_err(value_error)
    }
}

#[pymethods]
impl Learner {
    #[new]
    #[pyo3(signature = (kind, width, actions, numeric_name, population, reward, params, seed))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        width: u8,
        actions: u32,
        numeric_name: &str,
        population: usize,
        reward: f32,
        params: &str,
        seed: u64,
    ) -> PyResult<Self> {
        let numeric = numeric(numeric_name)?;
        if !(1..=lcs_nostd::MAX_BITS as u8).contains(&width) {
            return Err(value_error(format!(
                "{width} inputs: a learner takes 1 to {} binary inputs",
                lcs_nostd::MAX_BITS
            )));
        }
        let (inner, params): (Box<dyn Learn>, Value) = match kind {
            "xcs" => {
                let defaults = xcs_mux_params(reward, population);
                let params: XcsParams = overlaid(&defaults, params, "XCS params")?;
                let actions = u8::try_from(actions)
                    .map_err(|_| value_error(format!("{actions} actions: too many for XCS")))?;
                let learner = with_numeric!(numeric, S => with_capacity!(population, N => {
                    Xcs::<S, N>::new(params, width, actions, seed)
                        .map(|xcs| Box::new(xcs) as Box<dyn Learn>)
                }))
                .map_err(value_error)?
                .map_err(value_error)?;
                (learner, json!(params))
            }
            "strength" => {
                let params: lcs_nostd::Params = overlaid(&mux_params(), params, "strength params")?;
                check_params(&params, &[("reward", reward)], numeric)?;
                let action_bits = action_bits(actions);
                let shape = Shape::new(width, action_bits).map_err(value_error)?;
                let learner = with_numeric!(numeric, S => with_capacity!(population, N => {
                    ClassifierSystem::<S, N>::new(shape, params, seed).map(|lcs| {
                        Box::new(Strengths { lcs, action_bits }) as Box<dyn Learn>
                    })
                }))
                .map_err(value_error)?
                .map_err(value_error)?;
                (learner, json!(params))
            }
            other => {
                return Err(value_error(format!(
                    "learner {other:?}: expected \"xcs\" or \"strength\""
                )))
            }
        };
        Ok(Self {
            inner,
            width,
            actions,
            params,
        })
    }

    /// Learns `trials` single-step problems, each a sample drawn uniformly
    /// from `inputs` (bit `i` of an input is feature `i`) with its right
    /// action in `labels`: an explore decision, paid `reward` when right
    /// and 0 when wrong. The draws come from `seed`.
    fn fit(
        &mut self,
        py: Python<'_>,
        inputs: Vec<u32>,
        labels: Vec<u32>,
        trials: u64,
        reward: f32,
        seed: u64,
    ) -> PyResult<()> {
        if inputs.is_empty() || inputs.len() != labels.len() {
            return Err(value_error(format!(
                "{} inputs and {} labels: fit needs as many of each, at least one",
                inputs.len(),
                labels.len()
            )));
        }
        if let Some(label) = labels.iter().find(|&&l| l >= self.actions) {
            return Err(value_error(format!(
                "label {label}: the learner has {} actions",
                self.actions
            )));
        }
        let messages = inputs
            .iter()
            .map(|&input| self.message(input))
            .collect::<PyResult<Vec<_>>>()?;
        let inner = &mut self.inner;
        py.detach(|| {
            let mut rng = sample_rng(seed);
            for _ in 0..trials {
                let k = rng.below(messages.len() as u32) as usize;
                let action = inner.decide(messages[k], true)?;
                let paid = if action == labels[k] { reward } else { 0.0 };
                inner.reward(Some(paid), true)?;
                inner.end_problem();
            }
            Ok(())
        })
        .map_err(|e: String| value_error(e))
    }

    /// The frozen learner's action for each of `inputs`, from a copy: the
    /// learner itself is left as it was, so the same inputs get the same
    /// answers every time.
    fn predict(&self, py: Python<'_>, inputs: Vec<u32>) -> PyResult<Vec<u32>> {
        let messages = inputs
            .iter()
            .map(|&input| self.message(input))
            .collect::<PyResult<Vec<_>>>()?;
        let mut frozen = self.inner.copy();
        py.detach(|| {
            messages
                .iter()
                .map(|&m| frozen.answer(m))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(|e: String| value_error(e))
    }

    /// The action for `input` (an int, bit `i` the observation's bit `i`);
    /// an `explore` decision learns from the reward that follows.
    fn decide(&mut self, input: u32, explore: bool) -> PyResult<u32> {
        let message = self.message(input)?;
        self.inner.decide(message, explore).map_err(value_error)
    }

    /// Pays the last decision `reward` (`None`: no verdict this step);
    /// `done` when the problem ended with it.
    #[pyo3(signature = (reward, done))]
    fn reward(&mut self, reward: Option<f32>, done: bool) -> PyResult<()> {
        self.inner.reward(reward, done).map_err(value_error)
    }

    /// Ends the problem under way (after the last step, done or cut short).
    fn end_problem(&mut self) {
        self.inner.end_problem();
    }

    /// The population as JSON: a list of classifiers.
    fn population(&self) -> String {
        self.inner.population(self.width).to_string()
    }

    /// The learner's counters as JSON.
    fn stats(&self) -> String {
        self.inner.stats().to_string()
    }

    /// The parameters the learner runs, its defaults and the overrides, as JSON.
    fn params(&self) -> String {
        self.params.to_string()
    }
}
