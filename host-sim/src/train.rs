//! Training the robot: modular shaping, holistic training and the monolithic
//! baseline, with the paper's performance figure (correct moves over all
//! moves since the start), a moving window, and frozen exploit evaluations.
//!
//! The teacher rewards every cycle, so each cycle is a one-step problem for
//! the classifier systems: the bucket-brigade chain is closed after every
//! cycle and carries nothing between cycles.

use crate::plot::CurvePoint;
use crate::teacher;
use crate::world::{Event, Map, World, WorldConfig, WorldError};
use lcs_nostd::robot::{Controller, Move, Node, Percept, Plan, Trace, NODES};
use lcs_nostd::{Stats, Strength};
use std::collections::VecDeque;

/// How the controller is trained.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum TrainMode {
    /// Level 1 on its own teacher signals, frozen; then level 2; then level 3.
    Modular,
    /// All five systems at once, each rewarded for the whole move.
    Holistic,
    /// One classifier system on all 16 detector bits.
    Monolithic,
}

impl TrainMode {
    /// The mode's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            TrainMode::Modular => "modular",
            TrainMode::Holistic => "holistic",
            TrainMode::Monolithic => "monolithic",
        }
    }
}

/// One phase of a training schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// Name in reports.
    pub name: &'static str,
    /// The nodes that learn.
    pub learning: &'static [Node],
    /// Share of the total steps.
    pub share: f64,
    /// The teacher imposes the intended move (level-1 shaping: `AVOID` and
    /// `FINAL` read it instead of the untrained `SELECT`'s).
    pub trainer_intent: bool,
    /// The teacher drives the robot with the correct move while a level
    /// above is untrained: an untrained `SELECT` would keep the robot in a
    /// corner of the world and its bearings, an untrained `FINAL` against a
    /// wall. The controller's own move is still the one judged.
    pub trainer_drives: bool,
    /// Each node is rewarded for the whole move rather than for its own output.
    pub whole_credit: bool,
}

/// The phases of `mode`.
pub fn schedule(mode: TrainMode) -> &'static [Phase] {
    const LEVEL_1: &[Node] = &[Node::Chase, Node::Escape, Node::Avoid];
    match mode {
        TrainMode::Modular => &[
            Phase {
                name: "level 1",
                learning: LEVEL_1,
                share: 0.5,
                trainer_intent: true,
                trainer_drives: true,
                whole_credit: false,
            },
            Phase {
                name: "level 2",
                learning: &[Node::Select],
                share: 0.25,
                trainer_intent: false,
                trainer_drives: true,
                whole_credit: false,
            },
            Phase {
                name: "level 3",
                learning: &[Node::Final],
                share: 0.25,
                trainer_intent: false,
                trainer_drives: false,
                whole_credit: false,
            },
        ],
        TrainMode::Holistic => &[Phase {
            name: "holistic",
            learning: &Node::ALL,
            share: 1.0,
            trainer_intent: false,
            trainer_drives: false,
            whole_credit: true,
        }],
        TrainMode::Monolithic => &[Phase {
            name: "monolithic",
            learning: &[Node::Final],
            share: 1.0,
            trainer_intent: false,
            trainer_drives: false,
            whole_credit: true,
        }],
    }
}

/// Everything a training run needs besides the controller.
#[derive(Clone, Debug)]
pub struct TrainConfig {
    /// The schedule.
    pub mode: TrainMode,
    /// Learning cycles in all phases together.
    pub steps: u64,
    /// Seed of the training world (the controller has its own).
    pub seed: u64,
    /// The world map.
    pub map: Map,
    /// World parameters.
    pub world: WorldConfig,
    /// Reward for a correct output.
    pub reward: f32,
    /// Paid (as a negative reward) for a wrong output; 0 for none.
    pub penalty: f32,
    /// Moves in the moving window.
    pub window: usize,
    /// Frozen cycles in each exploit evaluation.
    pub eval_steps: u64,
    /// A curve point every this many cycles.
    pub curve_every: u64,
}

/// What one phase achieved.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PhaseReport {
    /// Phase name.
    pub name: String,
    /// Cycles in the phase.
    pub steps: u64,
    /// Correct-move ratio since the start of training, at the end of the phase.
    pub cumulative_ratio: f64,
    /// Correct-move ratio over the last window of the phase.
    pub window_ratio: f64,
    /// Correct-move ratio of the controller frozen after the phase.
    pub exploit_ratio: f64,
    /// The whole frozen evaluation after the phase.
    #[serde(skip)]
    pub evaluation: Evaluation,
    /// Objects caught during the phase.
    pub catches: u64,
    /// Episodes of the phase in which the object reached the lost radius.
    pub losses: u64,
    /// The curve of the phase.
    #[serde(skip)]
    pub curve: Vec<CurvePoint>,
}

/// Counts of an exploit evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// Cycles run.
    pub steps: u64,
    /// Correct moves.
    pub correct: u64,
    /// Objects caught.
    pub catches: u64,
    /// Episodes in which the object was lost.
    pub losses: u64,
    /// Per node: cycles in which it ran and its own output was correct.
    pub node_correct: [u64; NODES],
    /// Per node: cycles in which it ran.
    pub node_runs: [u64; NODES],
}

impl Evaluation {
    /// Per node: its own teacher's ratio over the cycles it ran.
    pub fn node_ratios(&self) -> [f64; NODES] {
        std::array::from_fn(|i| ratio(self.node_correct[i], self.node_runs[i]))
    }

    /// Correct moves over all moves.
    pub fn ratio(&self) -> f64 {
        ratio(self.correct, self.steps)
    }
}

fn ratio(correct: u64, total: u64) -> f64 {
    if total == 0 {
        0.0
    } else {
        correct as f64 / total as f64
    }
}

/// What the teacher says about one cycle.
struct Judgement {
    whole: bool,
    own: [bool; NODES],
}

/// Which nodes produced an output on this cycle.
fn ran(trace: &Trace) -> [bool; NODES] {
    let mut ran = [true; NODES];
    ran[Node::Chase as usize] = trace.chase.is_some();
    ran[Node::Escape as usize] = trace.escape.is_some();
    ran[Node::Avoid as usize] = trace.avoid.is_some();
    ran
}

fn judge(percept: &Percept, trace: &Trace) -> Judgement {
    let whole = teacher::correct_move(percept).accepts(trace.action);
    let mut own = [false; NODES];
    own[Node::Chase as usize] = trace
        .chase
        .is_some_and(|m| teacher::chase_correct(percept, m));
    own[Node::Escape as usize] = trace
        .escape
        .is_some_and(|d| teacher::escape_correct(percept, d));
    own[Node::Avoid as usize] = trace
        .avoid
        .is_some_and(|d| teacher::avoid_correct(percept, trace.intended.direction, d));
    own[Node::Select as usize] = teacher::select_correct(percept, trace.chose_escape);
    own[Node::Final as usize] =
        teacher::final_correct(percept, trace.intended.direction, trace.chose_avoid);
    Judgement { whole, own }
}

/// Why training or evaluation stopped.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The world could not be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A classifier system refused an input (a bug: the widths are fixed).
    #[error("classifier system: {0}")]
    Engine(#[from] lcs_nostd::Error),
    /// The link to the device failed.
    #[error(transparent)]
    Link(#[from] crate::link::LinkError),
}

/// Runs `controller` frozen for `steps` cycles in a world seeded by `seed`,
/// calling `visit` with the world once before the first cycle (`None`) and
/// after every cycle (with how the cycle ended).
pub fn evaluate<S: Strength, C: Controller<S>>(
    controller: &mut C,
    map: &Map,
    world: &WorldConfig,
    seed: u64,
    steps: u64,
    mut visit: impl FnMut(&World, Option<Event>),
) -> Result<Evaluation, TrainError> {
    let mut world = World::new(map.clone(), *world, seed)?;
    let mut eval = Evaluation::default();
    visit(&world, None);
    for _ in 0..steps {
        let percept = world.percept();
        let trace = controller.decide(&percept, &Plan::FROZEN)?;
        let judgement = judge(&percept, &trace);
        eval.correct += judgement.whole as u64;
        for (i, ran) in ran(&trace).into_iter().enumerate() {
            eval.node_runs[i] += ran as u64;
            eval.node_correct[i] += (ran && judgement.own[i]) as u64;
        }
        let event = world.apply(trace.action);
        eval.steps += 1;
        visit(&world, Some(event));
    }
    eval.catches = world.counters().catches;
    eval.losses = world.counters().losses;
    Ok(eval)
}

/// The seed of the evaluation worlds: unseen during training.
pub fn evaluation_seed(seed: u64) -> u64 {
    seed ^ 0xE7A1_0000_0000_0001
}

/// A controller that training can drive: one in this process (any
/// [`Controller`] that can be cloned), or one on a device behind a link
/// ([`crate::remote::Remote`]).
pub trait Trainee<S: Strength> {
    /// The frozen copy evaluations run.
    type Frozen: Controller<S> + Clone;
    /// One cycle.
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError>;
    /// Pays `reward` to the nodes `credit` names (see [`Controller::reinforce`]).
    fn reinforce(&mut self, credit: &[bool; NODES], reward: S) -> Result<(), TrainError>;
    /// Ends an episode in every system.
    fn end_episode(&mut self) -> Result<(), TrainError>;
    /// The teacher's verdict on the last cycle: `reward` to the nodes
    /// `credit` names, `penalty` (if any) to the others, then the end of the
    /// episode.
    fn settle(
        &mut self,
        credit: &[bool; NODES],
        reward: S,
        penalty: Option<S>,
    ) -> Result<(), TrainError> {
        self.reinforce(credit, reward)?;
        if let Some(penalty) = penalty {
            self.reinforce(&credit.map(|c| !c), penalty)?;
        }
        self.end_episode()
    }
    /// A copy to evaluate frozen; this controller is left as it is.
    fn frozen(&mut self) -> Result<Self::Frozen, TrainError>;
    /// Per-node counters (saturations and rounding losses among them).
    fn stats(&mut self) -> Result<[Stats; NODES], TrainError>;
}

impl<S: Strength, C: Controller<S> + Clone> Trainee<S> for C {
    type Frozen = C;
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError> {
        Ok(Controller::decide(self, percept, plan)?)
    }
    fn reinforce(&mut self, credit: &[bool; NODES], reward: S) -> Result<(), TrainError> {
        Controller::reinforce(self, credit, reward);
        Ok(())
    }
    fn end_episode(&mut self) -> Result<(), TrainError> {
        Controller::end_episode(self);
        Ok(())
    }
    fn frozen(&mut self) -> Result<C, TrainError> {
        Ok(self.clone())
    }
    fn stats(&mut self) -> Result<[Stats; NODES], TrainError> {
        Ok(Controller::stats(self))
    }
}

/// One training cycle, as [`train`] reports it.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Cycles so far, this one included.
    pub step: u64,
    /// What the robot sensed.
    pub percept: &'a Percept,
    /// What the controller decided.
    pub trace: &'a Trace,
    /// The whole move was correct.
    pub correct: bool,
    /// Correct moves over all moves since the start.
    pub cumulative: f64,
}

/// Trains `trainee` on `config`'s schedule; `observe` sees every cycle.
pub fn train<S: Strength, T: Trainee<S>>(
    trainee: &mut T,
    config: &TrainConfig,
    mut observe: impl FnMut(&Observation),
) -> Result<Vec<PhaseReport>, TrainError> {
    let mut world = World::new(config.map.clone(), config.world, config.seed)?;
    let reward = S::from_f32(config.reward);
    let penalty = (config.penalty > 0.0).then(|| S::from_f32(-config.penalty));
    let (mut step, mut correct) = (0u64, 0u64);
    let mut window: VecDeque<bool> = VecDeque::with_capacity(config.window);
    let mut window_correct = 0usize;
    let mut reports = Vec::new();
    for phase in schedule(config.mode) {
        let steps = (config.steps as f64 * phase.share).round() as u64;
        let before = world.counters();
        let mut curve = Vec::new();
        for _ in 0..steps {
            let percept = world.percept();
            let intent: Option<Move> = phase.trainer_intent.then(|| teacher::intended(&percept));
            let plan = Plan {
                intent,
                ..Plan::learning(phase.learning)
            };
            let trace = trainee.decide(&percept, &plan)?;
            let judgement = judge(&percept, &trace);
            let credit = if phase.whole_credit {
                [judgement.whole; NODES]
            } else {
                judgement.own
            };
            trainee.settle(&credit, reward, penalty)?;
            let executed = if phase.trainer_drives {
                teacher::correct_move(&percept).first()
            } else {
                trace.action
            };
            world.apply(executed);

            step += 1;
            correct += judgement.whole as u64;
            if window.len() == config.window.max(1) {
                window_correct -= window.pop_front().unwrap_or(false) as usize;
            }
            window.push_back(judgement.whole);
            window_correct += judgement.whole as usize;
            let cumulative = ratio(correct, step);
            if step.is_multiple_of(config.curve_every.max(1)) {
                curve.push(CurvePoint {
                    step,
                    cumulative,
                    window: ratio(window_correct as u64, window.len() as u64),
                });
            }
            observe(&Observation {
                step,
                percept: &percept,
                trace: &trace,
                correct: judgement.whole,
                cumulative,
            });
        }
        let mut frozen = trainee.frozen()?;
        let eval = evaluate(
            &mut frozen,
            &config.map,
            &config.world,
            evaluation_seed(config.seed),
            config.eval_steps,
            |_, _| {},
        )?;
        reports.push(PhaseReport {
            name: phase.name.to_string(),
            steps,
            cumulative_ratio: ratio(correct, step),
            window_ratio: ratio(window_correct as u64, window.len() as u64),
            exploit_ratio: eval.ratio(),
            evaluation: eval,
            catches: world.counters().catches - before.catches,
            losses: world.counters().losses - before.losses,
            curve,
        });
    }
    Ok(reports)
}

/// The hierarchy as trained and shipped: 64 classifiers per system.
pub type RobotHierarchy<S> = lcs_nostd::robot::Hierarchy<S, 64, 64, 64, 64, 64>;

/// The monolithic baseline, with the hierarchy's total of 320 classifiers.
pub type RobotMonolithic<S> = lcs_nostd::robot::Monolithic<S, 320>;

/// The shipped parameters for the robot's classifier systems (they live with
/// the controller, so the firmware uses the same).
pub use lcs_nostd::robot::robot_params;
