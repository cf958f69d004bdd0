//! Trial loops for the benchmark tasks: explore and exploit trials alternate,
//! exploit trials never run the GA (the strength learner's are frozen; XCS's
//! update their action sets with `exploit_updates`, on in both tasks' XCS
//! parameters), and a
//! moving window over the last exploit trials gives the learning curve.

use crate::env::Environment;
use crate::train::curve::{Better, Crossings, Window};
use lcs_nostd::xcs::{Xcs, XcsError, XcsMutation, XcsParams, XcsStats};
use lcs_nostd::{
    ClassifierSystem, Message, Mode, Params, Shape, Stats, Strength, Ternary, Xoshiro128,
};

/// What every run shares.
#[derive(Clone, Copy, Debug)]
pub struct RunConfig {
    /// Trials in all, explore and exploit together.
    pub trials: u32,
    /// Seed of the learner; the environment draws from a stream derived from it.
    pub seed: u64,
    /// Learning parameters.
    pub params: Params,
    /// Reward for a correct answer (mux) or for reaching food (maze).
    pub reward: f32,
    /// Exploit trials in the moving window.
    pub window: usize,
    /// A curve point every this many trials.
    pub curve_every: u32,
    /// Keep every exploit trial's figure ([`Outcome::exploits`]; empty
    /// otherwise, so that a long run holds no list it will not write).
    pub keep_exploits: bool,
}

/// One point of a learning curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TrialPoint {
    /// Trials done.
    pub trial: u32,
    /// Moving-window exploit figure: accuracy (mux) or steps to food (maze).
    pub value: f64,
}

/// The outcome of a run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Outcome {
    /// Final moving-window figure over the last `window` exploit trials.
    pub value: f64,
    /// First trial at which each threshold was met by a full window, in the
    /// order the caller gave the thresholds.
    pub reached: Vec<Option<u64>>,
    /// Exploit trials that ended at the step limit, not done (a maze's
    /// trial that found no food), over the whole run.
    pub exploit_timeouts: u64,
    /// The share of the last `window` exploit trials that ended so.
    pub timeout_share: f64,
    /// The learning curve.
    #[serde(skip)]
    pub curve: Vec<TrialPoint>,
    /// Every exploit trial, in order, when [`RunConfig::keep_exploits`]: its
    /// trial number and its figure (mux: 1 for a right answer, 0 for a
    /// wrong one; maze: the steps it took).
    #[serde(skip)]
    pub exploits: Vec<(u32, u32)>,
    /// The system's counters at the end.
    pub stats: Stats,
}

/// Tracks the curve and the first trial each threshold was met.
struct Tracker {
    crossings: Crossings,
    timeouts: Window,
    exploit_timeouts: u64,
    curve: Vec<TrialPoint>,
    exploits: Vec<(u32, u32)>,
    keep_exploits: bool,
    every: u32,
}

impl Tracker {
    fn new(config: &RunConfig, thresholds: &[f64], better: Better) -> Self {
        Self {
            crossings: Crossings::new(config.window, thresholds, better),
            timeouts: Window::new(config.window),
            exploit_timeouts: 0,
            curve: Vec::new(),
            exploits: Vec::new(),
            keep_exploits: config.keep_exploits,
            every: config.curve_every.max(1),
        }
    }

    fn exploit(&mut self, trial: u32, value: u32, timed_out: bool) {
        self.timeouts.push(timed_out.into());
        self.exploit_timeouts += u64::from(timed_out);
        self.crossings.push(trial.into(), value);
        if self.keep_exploits {
            self.exploits.push((trial, value));
        }
    }

    fn after(&mut self, trial: u32) {
        if trial.is_multiple_of(self.every) {
            self.curve.push(TrialPoint {
                trial,
                value: self.crossings.mean(),
            });
        }
    }

    fn finish(self, stats: Stats) -> Outcome {
        Outcome {
            value: self.crossings.mean(),
            reached: self.crossings.reached().to_vec(),
            exploit_timeouts: self.exploit_timeouts,
            timeout_share: self.timeouts.mean(),
            curve: self.curve,
            exploits: self.exploits,
            stats,
        }
    }
}

/// The benchmarks' default sizes and rewards, which `host-sim mux` and
/// `maze` run with and their `--help` shows.
pub mod defaults {
    /// The widest multiplexer that takes the smaller defaults.
    pub const SMALL_MUX_BITS: u8 = 6;
    /// `host-sim mux`'s trials: up to [`SMALL_MUX_BITS`] bits, and wider.
    pub const MUX_TRIALS: [u32; 2] = [50_000, 200_000];
    /// `host-sim mux`'s classifiers: up to [`SMALL_MUX_BITS`] bits, and wider.
    pub const MUX_POPULATION: [usize; 2] = [400, 800];
    /// `host-sim mux --learner strength`'s reward for a right answer.
    pub const MUX_REWARD: f32 = 100.0;
    /// `host-sim mux`'s reward for a right answer with XCS, the default
    /// learner: XCS's 1000, of which `eps0` is 1% ([`super::xcs_mux_params`]).
    pub const XCS_MUX_REWARD: f32 = 1000.0;
    /// `host-sim maze`'s trials.
    pub const MAZE_TRIALS: u32 = 10_000;
    /// `host-sim maze`'s classifiers.
    pub const MAZE_POPULATION: usize = 400;
    /// `host-sim maze`'s reward for food.
    pub const MAZE_REWARD: f32 = 1000.0;
}

/// The shipped parameters for the multiplexer.
pub fn mux_params() -> Params {
    Params::default()
}

/// The shipped parameters for the woods mazes: ZCS's strength-conserving GA
/// (offspring take half their parents' strength), ZCS's covering threshold
/// phi = 0.5, a loser tax of half the bid (about ZCS's tau = 0.1 of strength
/// at C_bid 0.2), more bid noise for exploration, and no life tax (states
/// far from food are visited rarely; taxing their rules between visits cost
/// about half a step on Woods1).
pub fn maze_params() -> Params {
    Params {
        conserve_strength: true,
        life_tax: 0.0,
        cover_threshold: 0.5,
        bid_tax: 0.5,
        bid_noise: 0.15,
        ..Params::default()
    }
}

/// A stream for the environment, independent of the learner's.
fn environment_rng(seed: u64) -> Xoshiro128 {
    Xoshiro128::from_u64(seed ^ 0x5EED_0FE4_E100_0000)
}

/// A boxed learner (large capacities would not fit the stack) for a run.
fn learner<S: Strength, const N: usize>(
    shape: Shape,
    config: &RunConfig,
) -> Result<Box<ClassifierSystem<S, N>>, lcs_nostd::Error> {
    Ok(Box::new(ClassifierSystem::new(
        shape,
        config.params,
        config.seed,
    )?))
}

/// Odd trials explore, even trials exploit.
fn trial_mode(trial: u32) -> Mode {
    if trial % 2 == 1 {
        Mode::Explore
    } else {
        Mode::Exploit
    }
}

/// Runs `env`: odd trials explore (and learn), even trials exploit, frozen,
/// and their figures (the environment's [`Environment::score`]) feed the
/// moving window. `thresholds` are window means to time, met when the mean
/// is `better` than or equal to them.
pub fn run<S: Strength, const N: usize>(
    env: &mut impl Environment,
    config: &RunConfig,
    thresholds: &[f64],
    better: Better,
    mut progress: impl FnMut(u32),
) -> Result<Outcome, lcs_nostd::Error> {
    let shape = Shape::new(env.condition_bits(), env.action_bits())?;
    let mut lcs = learner::<S, N>(shape, config)?;
    let mut rng = environment_rng(config.seed);
    let mut tracker = Tracker::new(config, thresholds, better);
    let reward = S::from_f32(config.reward);
    for trial in 1..=config.trials {
        let mode = trial_mode(trial);
        let explore = mode == Mode::Explore;
        env.reset(&mut rng);
        let (mut steps, mut done) = (0, false);
        while steps < env.max_steps() {
            steps += 1;
            let decision = lcs.step(&[env.sense()], mode)?;
            let feedback = env.execute(decision.action);
            // An exploit step is paid nothing: it learns nothing.
            if let (Some(right), true) = (feedback.reward, explore) {
                lcs.reward(if right { reward } else { S::ZERO });
            }
            if feedback.done {
                done = true;
                break;
            }
        }
        lcs.end_episode();
        if !explore {
            tracker.exploit(trial, env.score(steps), !done);
        }
        tracker.after(trial);
        progress(trial);
    }
    Ok(tracker.finish(lcs.stats()))
}

/// XCS's parameters for the multiplexer paying `reward`, XCSF's: Butz and
/// Wilson's values (issue 25 lists them), `eps0` 1% of the reward, the
/// population bound `population` micro-classifiers, and XCSF's ways where
/// it departs from Butz and Wilson's pseudo-code: self-adaptive mutation,
/// the error measured before the prediction is updated, and exploit
/// trials that update their action sets (docs/peers.md has the figures
/// of each).
pub fn xcs_mux_params(reward: f32, population: usize) -> XcsParams {
    XcsParams {
        eps0: reward / 100.0,
        max_population: population as u32,
        mutation: XcsMutation::SelfAdaptive,
        error_first: true,
        exploit_updates: true,
        ..XcsParams::default()
    }
}

/// XCS's parameters for the woods paying `reward` at food: the
/// multiplexer's ([`xcs_mux_params`]) with Wilson's discount `gamma` 0.71
/// for the multi-step update. Exploit trials update their action sets
/// there too: a frozen exploit policy loops until the step limit.
pub fn xcs_maze_params(reward: f32, population: usize) -> XcsParams {
    XcsParams {
        gamma: 0.71,
        ..xcs_mux_params(reward, population)
    }
}

/// The outcome of an XCS run: the figures of [`Outcome`] (its `stats` the
/// XCS counters of the same names: steps, explore steps as learning steps
/// (exploit steps that update their action sets not among them), covers,
/// GA runs, arithmetic) and the XCS counters and population at the end.
#[derive(Clone, Debug)]
pub struct XcsOutcome {
    /// The figures, as the strength-based learner's run gives them.
    pub outcome: Outcome,
    /// The XCS learner's counters.
    pub stats: XcsStats,
    /// Macro-classifiers at the end.
    pub macro_classifiers: usize,
    /// Micro-classifiers (the sum of numerosities) at the end.
    pub micro_classifiers: u32,
    /// Each macro-classifier's condition, action and numerosity at the end.
    pub rules: Vec<(Ternary, u8, u16)>,
}

/// Runs `env` with Wilson's XCS, trials as [`run`] runs them (odd trials
/// explore and learn, even ones exploit: they run no GA and, with
/// [`XcsParams::exploit_updates`], update their action sets).
/// Actions are the `2^action_bits` values of the environment's action
/// message; the reward of a step the environment pays goes to the action
/// set that took it, as the final reward of the trial when it is done
/// (`reward(r, true)`), else as the step's `r` of `P = r + gamma max PA`.
///
/// # Errors
///
/// What [`Xcs::new`] refuses.
pub fn run_xcs<S: Strength, const N: usize>(
    env: &mut impl Environment,
    config: &RunConfig,
    params: XcsParams,
    thresholds: &[f64],
    better: Better,
    mut progress: impl FnMut(u32),
) -> Result<XcsOutcome, XcsError> {
    let action_bits = env.action_bits();
    let actions = 1u32 << action_bits;
    if actions > lcs_nostd::xcs::MAX_ACTIONS as u32 {
        return Err(XcsError::Actions);
    }
    let mut xcs: Box<Xcs<S, N>> = Box::new(Xcs::new(
        params,
        env.condition_bits(),
        actions as u8,
        config.seed,
    )?);
    let mut rng = environment_rng(config.seed);
    let mut tracker = Tracker::new(config, thresholds, better);
    let reward = S::from_f32(config.reward);
    for trial in 1..=config.trials {
        let explore = trial_mode(trial) == Mode::Explore;
        env.reset(&mut rng);
        let (mut steps, mut done) = (0, false);
        while steps < env.max_steps() {
            steps += 1;
            let decision = xcs.decide(env.sense(), explore)?;
            let action = Message::new(decision.action.into(), action_bits)
                .expect("the action fits the environment's action width");
            let feedback = env.execute(action);
            let paid = match feedback.reward {
                Some(true) => reward,
                _ => S::ZERO,
            };
            xcs.reward(paid, feedback.done)?;
            if feedback.done {
                done = true;
                break;
            }
        }
        if !done {
            // Cut short at the step limit: the waiting action set is dropped.
            xcs.end_problem();
        }
        if !explore {
            tracker.exploit(trial, env.score(steps), !done);
        }
        tracker.after(trial);
        progress(trial);
    }
    let stats = xcs.stats();
    let as_stats = Stats {
        steps: stats.explore_steps.wrapping_add(stats.exploit_steps),
        learning_steps: stats.explore_steps,
        covers: stats.covers,
        ga_runs: stats.ga_runs,
        arith: stats.arith,
    };
    Ok(XcsOutcome {
        outcome: tracker.finish(as_stats),
        stats,
        macro_classifiers: xcs.classifiers().len(),
        micro_classifiers: xcs.micro_population(),
        rules: xcs
            .classifiers()
            .iter()
            .map(|c| (c.condition, c.action, c.numerosity))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_need_a_full_window() {
        let config = RunConfig {
            trials: 0,
            seed: 0,
            params: Params::default(),
            reward: 1.0,
            window: 2,
            curve_every: 1,
            keep_exploits: false,
        };
        let mut t = Tracker::new(&config, &[0.9], Better::Higher);
        t.exploit(2, 1, false);
        assert_eq!(t.crossings.reached(), [None]);
        t.exploit(4, 1, true);
        assert_eq!(t.crossings.reached(), [Some(4)]);
        t.exploit(6, 1, false);
        let outcome = t.finish(Stats::default());
        assert_eq!(outcome.exploit_timeouts, 1);
        assert_eq!(outcome.timeout_share, 0.5, "one of the last two");
    }

    #[test]
    fn xcs_learns_the_six_multiplexer() {
        use crate::env::mux::{Multiplexer, MuxTask};
        let config = RunConfig {
            trials: 20_000,
            seed: 1,
            params: Params::default(),
            reward: defaults::XCS_MUX_REWARD,
            window: 1000,
            curve_every: 100,
            keep_exploits: false,
        };
        let mut task = MuxTask::new(Multiplexer::new(6).unwrap());
        let params = xcs_mux_params(config.reward, 400);
        let run = run_xcs::<lcs_nostd::I16F16, 400>(
            &mut task,
            &config,
            params,
            &[0.99],
            Better::Higher,
            |_| {},
        )
        .unwrap();
        // Seed 1 reaches 99% at trial 7,372 (pair 3,686), 1.000 at the end.
        assert!(
            run.outcome.reached[0].is_some_and(|t| t <= 10_000),
            "{:?}",
            run.outcome.reached
        );
        assert!(run.outcome.value >= 0.99);
        assert!(run.micro_classifiers <= 400);
        assert_eq!(run.outcome.stats.learning_steps, 10_000);
    }
    /// XCS on Woods1 as `host-sim maze --learner xcs` runs it: N = 400,
    /// 5,000 explore/exploit pairs, the 50-step limit.
    fn xcs_woods1<S: Strength>(seed: u64) -> XcsOutcome {
        use crate::env::woods::{Maze, WoodsTask, WOODS1};
        let maze = Maze::parse(WOODS1, "O", "F").unwrap();
        let config = RunConfig {
            trials: 10_000,
            seed,
            params: maze_params(),
            reward: defaults::MAZE_REWARD,
            window: 1000,
            curve_every: 100,
            keep_exploits: false,
        };
        let params = xcs_maze_params(config.reward, 400);
        run_xcs::<S, 400>(
            &mut WoodsTask::new(&maze),
            &config,
            params,
            &[],
            Better::Lower,
            |_| {},
        )
        .unwrap()
    }

    /// Seed 1 measured: 1.711 steps to food over the last 1000 exploit
    /// trials in I16F16, 1.705 in f32, none cut off at 50 steps (seeds
    /// 1-10: 1.681-1.810; the optimum is 1.6875, XCSF's 1.68-1.73). With
    /// the exploit trials frozen (`exploit_updates` off) the frozen policy
    /// loops in a few states until the step limit: 6.856. The bounds hold
    /// what is measured, with margin, so that a change for the worse shows.
    #[test]
    fn xcs_finds_the_food_in_woods1() {
        for (name, run, bound) in [
            ("I16F16", xcs_woods1::<lcs_nostd::I16F16>(1), 1.8),
            ("f32", xcs_woods1::<f32>(1), 1.8),
        ] {
            let outcome = &run.outcome;
            let steps = outcome.value;
            assert!(steps <= bound, "{name}: {steps} steps to food");
            assert!(steps >= 1.6875, "{name}: below the optimum: {steps}");
            // Trials that found the food take about the optimum.
            let cut = outcome.timeout_share * 1000.0;
            let found = (steps * 1000.0 - 50.0 * cut) / (1000.0 - cut);
            assert!(found <= 1.8, "{name}: {found} steps when found");
            assert!(outcome.timeout_share <= 0.01, "{name}");
            assert!(run.micro_classifiers <= 400);
            assert_eq!(run.outcome.stats.arith.saturations, 0, "{name}");
        }
    }

    #[test]
    fn xcs_woods1_runs_are_deterministic() {
        let [a, b] = [1, 1].map(xcs_woods1::<lcs_nostd::I16F16>);
        assert_eq!(a.outcome.value, b.outcome.value);
        assert_eq!(a.outcome.curve, b.outcome.curve);
        assert_eq!(a.stats, b.stats);
        assert_eq!(a.macro_classifiers, b.macro_classifiers);
    }
}
