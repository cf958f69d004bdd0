//! Training the robot: modular shaping, holistic training and the monolithic
//! baseline, with the paper's performance figure (correct moves over all
//! moves since the start), a moving window, each system's own ratio, and
//! frozen exploit evaluations.
//!
//! **The judged move is always the controller's own**: the move its effectors
//! would execute, on every cycle of every phase. While a trainer drives the
//! robot during shaping ([`Driver::Teacher`]), the world executes the
//! teacher's move, but the ratio still counts the controller's output.
//!
//! Modular shaping follows the paper: the basic systems (`CHASE`, `ESCAPE`,
//! `AVOID`) learn on their own teacher signals, each until its own window
//! ratio reaches the threshold, and are then frozen; then `SELECT`, then
//! `FINAL`, the same way; then the shaped controller operates with nothing
//! learning for the rest of the steps. Holistic training rewards only the
//! final action and lets the bucket brigade carry the reward down.

use crate::env::policy::random_move;
use crate::env::teacher;
use crate::env::world::{Event, Map, Variation, World, WorldConfig, WorldError};
use crate::train::curve::{Better, Crossings, CurvePoint, Window};
use crate::train::task::{TaskFigures, TaskRecorder};
use lcs_nostd::robot::{
    Controller, Inputs, Move, Node, NodeMap, NodeSet, Percept, Plan, Trace, Wiring, NODES,
};
use lcs_nostd::xcs::XcsParams;
use lcs_nostd::{Arith, Params, Stats, Strength, Xoshiro128};

/// How the controller is trained.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum TrainMode {
    /// The paper's modular shaping: level 1 on its own teacher signals until
    /// good, frozen; then level 2; then level 3; then operation.
    Modular,
    /// All five systems at once, the reward only at the final action.
    Holistic,
    /// One classifier system on all 16 detector bits.
    Monolithic,
}

impl TrainMode {
    /// The nodes a run of this mode puts on Wilson's XCS unless told
    /// otherwise: `AVOID` and `FINAL` in modular shaping, which on the raw
    /// wiring their classifier systems do not learn (frozen 0.665 against
    /// 0.977, seeds 1-20, docs/robot-table.md); none in holistic training
    /// and the monolithic baseline, whose own tunings are for classifier
    /// systems.
    pub fn xcs_nodes(self) -> NodeSet {
        match self {
            TrainMode::Modular => NodeSet::of(&[Node::Avoid, Node::Final]),
            TrainMode::Holistic | TrainMode::Monolithic => NodeSet::EMPTY,
        }
    }

    /// The shaping threshold of a run with `xcs_nodes` on XCS (modular
    /// shaping's; the other modes have no phases to end).
    pub fn shaping_threshold(xcs_nodes: NodeSet) -> f64 {
        if xcs_nodes.is_empty() {
            defaults::SHAPING_THRESHOLD
        } else {
            defaults::SHAPING_THRESHOLD_XCS
        }
    }

    /// The mode's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            TrainMode::Modular => "modular",
            TrainMode::Holistic => "holistic",
            TrainMode::Monolithic => "monolithic",
        }
    }

    /// The engine parameters a run of this mode starts from (flags then
    /// override them): the robot's shipped ones ([`robot_params`]) for
    /// modular shaping, which they were tuned for, and for holistic
    /// training and the monolithic baseline the best setting of each
    /// mode's own grid search (docs/tuning.md), so that a comparison of
    /// the modes does not run two of them on another mode's tuning.
    pub fn params(self) -> Params {
        let shipped = robot_params();
        match self {
            TrainMode::Modular | TrainMode::Monolithic => shipped,
            // Rare uniform exploration: a whole chain of five systems is
            // right only when none of them explores; a low bid tax: the
            // many matched losers of a system learning only through the
            // brigade would otherwise drain below any income it gets.
            TrainMode::Holistic => Params {
                explore_uniform: 0.05,
                bid_tax: 0.01,
                ..shipped
            },
        }
    }

    /// The penalty a wrong output pays in a run of this mode unless
    /// `--penalty` says otherwise (docs/tuning.md): in holistic training
    /// a penalty at `FINAL` is not passed down (a consumer passes on only
    /// what it earned), so it only weakens the chain's last link.
    pub fn penalty(self) -> f32 {
        match self {
            TrainMode::Modular => defaults::PENALTY,
            TrainMode::Holistic => 0.0,
            TrainMode::Monolithic => 300.0,
        }
    }
}

/// Where a training run's rewards come from.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Feedback {
    /// The teacher's verdict on every cycle, where the mode's schedule
    /// gives it ([`RewardAt`]).
    Teacher,
    /// Only the events that decide an episode, at the final action
    /// ([`RewardAt::Episode`]): no teacher signal at any node, the
    /// controller always drives, nothing is frozen on a verdict. Holistic
    /// training and the monolithic baseline only.
    EpisodeEnd,
}

impl Feedback {
    /// The name its flag takes.
    pub fn name(self) -> &'static str {
        match self {
            Feedback::Teacher => "teacher",
            Feedback::EpisodeEnd => "episode-end",
        }
    }
}

/// Who moves the robot in the world during a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Driver {
    /// The trainer: the world executes the teacher's correct move (or, at
    /// probability [`TrainConfig::trainer_random`], a random one), so the
    /// systems being shaped do not depend on coordinators that have not been
    /// trained yet. The controller's own move is still the one judged.
    Teacher,
    /// The controller's own move.
    Controller,
}

/// Where the trainer's reward enters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardAt {
    /// Each learning system, on its own signal (modular shaping).
    Own,
    /// The final action only (`FINAL`, or the monolithic system), on the whole move.
    Final,
    /// Nowhere: nothing learns.
    Nowhere,
    /// The final action, only at the events that decide an episode (see
    /// [`consequence`]), after the world has moved.
    Episode,
}

/// How long a phase lasts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Until {
    /// Each learning system learns until its performance level (its own
    /// ratio on its greedy answers over the shaping window) reaches the
    /// shaping threshold and is then frozen; the phase ends when all are
    /// frozen, or at the shaping cap.
    Shaped,
    /// The rest of the steps.
    Rest,
}

/// One phase of a training schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// Name in reports.
    pub name: &'static str,
    /// The nodes that learn.
    pub learning: &'static [Node],
    /// Who moves the robot.
    pub driver: Driver,
    /// Where the reward enters.
    pub reward: RewardAt,
    /// How long it lasts.
    pub until: Until,
}

/// The phases of `mode` under `feedback` (modular shaping has only the
/// teacher's: [`TrainConfig::validate`] refuses it the other).
pub fn schedule(mode: TrainMode, feedback: Feedback) -> &'static [Phase] {
    const LEVEL_1: &[Node] = &[Node::Chase, Node::Escape, Node::Avoid];
    const fn consequences(learning: &'static [Node]) -> Phase {
        Phase {
            name: "consequences",
            learning,
            driver: Driver::Controller,
            reward: RewardAt::Episode,
            until: Until::Rest,
        }
    }
    if feedback == Feedback::EpisodeEnd {
        // The monolithic system learns in FINAL's slot.
        return match mode {
            TrainMode::Monolithic => const { &[consequences(&[Node::Final])] },
            TrainMode::Modular | TrainMode::Holistic => const { &[consequences(&Node::ALL)] },
        };
    }
    match mode {
        TrainMode::Modular => &[
            Phase {
                name: "level 1",
                learning: LEVEL_1,
                driver: Driver::Teacher,
                reward: RewardAt::Own,
                until: Until::Shaped,
            },
            Phase {
                name: "level 2",
                learning: &[Node::Select],
                driver: Driver::Teacher,
                reward: RewardAt::Own,
                until: Until::Shaped,
            },
            Phase {
                name: "level 3",
                learning: &[Node::Final],
                driver: Driver::Teacher,
                reward: RewardAt::Own,
                until: Until::Shaped,
            },
            Phase {
                name: "operation",
                learning: &[],
                driver: Driver::Controller,
                reward: RewardAt::Nowhere,
                until: Until::Rest,
            },
        ],
        TrainMode::Holistic => &[Phase {
            name: "holistic",
            learning: &Node::ALL,
            driver: Driver::Teacher,
            reward: RewardAt::Final,
            until: Until::Rest,
        }],
        TrainMode::Monolithic => &[Phase {
            name: "monolithic",
            learning: &[Node::Final],
            driver: Driver::Teacher,
            reward: RewardAt::Final,
            until: Until::Rest,
        }],
    }
}

/// When a shaped system is good enough to freeze: its performance level is
/// its own ratio on the answers it would give exploiting (its greedy
/// answers, free of exploration), over a moving window.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Shaping {
    /// A system freezes once its greedy answers over the last `window`
    /// cycles are right this often.
    pub threshold: f64,
    /// Cycles in a system's own window.
    pub window: usize,
    /// A shaped phase ends after this many cycles even if a system has not
    /// reached the threshold (it is then frozen as it is).
    pub cap: u64,
}

/// Everything a training run needs besides the controller.
#[derive(Clone, Debug)]
pub struct TrainConfig {
    /// The schedule.
    pub mode: TrainMode,
    /// What the hierarchy's level 1 reads (the monolithic baseline reads all 16 bits).
    pub inputs: Inputs,
    /// How the hierarchy's lists are wired (the monolithic baseline has none).
    pub wiring: Wiring,
    /// Cycles in all phases together.
    pub steps: u64,
    /// Seed of the training world (the controller has its own).
    pub seed: u64,
    /// The world map (training starts on it, and evaluations run on it).
    pub map: Map,
    /// Where `map` came from, for reports: its file, or the built-in paper map.
    pub map_name: String,
    /// How the training world changes between episodes.
    pub variation: Variation,
    /// World parameters.
    pub world: WorldConfig,
    /// Reward for a correct output.
    pub reward: f32,
    /// Paid (as a negative reward) for a wrong output; 0 for none.
    pub penalty: f32,
    /// Modular shaping's freezing rule.
    pub shaping: Shaping,
    /// While the trainer drives, the probability that its move is a random
    /// one instead of the teacher's: the systems being shaped then also see
    /// the states a robot that is not yet right gets into (lost objects,
    /// walls), not only a perfect robot's.
    pub trainer_random: f32,
    /// Moves in the moving window.
    pub window: usize,
    /// Frozen cycles in each exploit evaluation.
    pub eval_steps: u64,
    /// A curve point every this many cycles.
    pub curve_every: u64,
    /// The hierarchy's nodes on XCS (none by default).
    pub xcs: XcsNodes,
    /// Where the rewards come from.
    pub reward_at: Feedback,
    /// Under [`Feedback::EpisodeEnd`], what every cycle costs (0 for
    /// nothing).
    pub cycle_cost: f32,
}

/// How reports name the built-in paper map.
pub const PAPER_MAP_NAME: &str = "the built-in paper map";

/// The most cycles a training run may take.
pub const MAX_STEPS: u64 = 100_000_000;

/// The most cycles a frozen evaluation may take.
pub const MAX_EVAL_STEPS: u64 = 10_000_000;

/// A [`TrainConfig`] field outside the values it may take.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{field} {value}: must be {range}")]
pub struct TrainConfigError {
    /// The field, as `TrainConfig` (and the command line's flag, with `-`
    /// for `_`) names it.
    pub field: &'static str,
    /// Its value, as its own type prints it.
    pub value: String,
    /// The values it may take.
    pub range: &'static str,
}

/// The defaults of a training run, shared by the command line and
/// [`TrainConfig::new`].
pub mod defaults {
    /// Cycles of a run.
    pub const STEPS: u64 = 300_000;
    /// Reward for a correct output.
    pub const REWARD: f32 = 100.0;
    /// Penalty for a wrong output in modular shaping
    /// ([`TrainMode::penalty`](super::TrainMode::penalty) for the others):
    /// at 30 times the reward, a rule must be right 97% of the time to keep
    /// a positive strength, which is what drives overgeneral rules out.
    pub const PENALTY: f32 = 3000.0;
    /// Modular shaping: a system freezes once its greedy answers are right
    /// this often over the shaping window, with every node on its
    /// classifier system.
    pub const SHAPING_THRESHOLD: f64 = 0.99;
    /// The same with a node on XCS ([`TrainMode::xcs_nodes`](super::TrainMode::xcs_nodes),
    /// the modular default): 1, so that each phase runs to its cap. An
    /// XCS node's window passes 0.99 while its population still
    /// generalises (frozen at 0.99, seeds 1-20: 0.940 against 0.977 at 1;
    /// docs/robot-table.md).
    pub const SHAPING_THRESHOLD_XCS: f64 = 1.0;
    /// Modular shaping: cycles in a system's window.
    pub const SHAPING_WINDOW: usize = 5000;
    /// Probability of a random move while the trainer drives.
    pub const TRAINER_RANDOM: f32 = 0.5;
    /// Moves in the moving window of the correct-move ratio.
    pub const WINDOW: usize = 1000;
    /// Frozen cycles in each exploit evaluation.
    pub const EVAL_STEPS: u64 = 20_000;
    /// Curve points per run.
    pub const CURVE_POINTS: u64 = 400;
    /// XCS's population bound `N` at a node XCS runs: `AVOID`'s moves
    /// need it (docs/architecture.md, "XCS at the nodes").
    pub const XCS_POPULATION: u32 = lcs_nostd::robot::NODE_XCS_PARAMS.max_population;
}

impl TrainConfig {
    /// Checks every field against the values it may take (the world's
    /// with [`WorldConfig::validate`]), NaN never among them; [`train`]
    /// refuses a configuration that does not pass.
    ///
    /// # Errors
    ///
    /// The first field out of its range; the world's error as
    /// [`TrainError::World`].
    pub fn validate(&self) -> Result<(), TrainError> {
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        let xcs = self.xcs.nodes;
        let xcs_count = xcs.iter().count();
        let names = || xcs.iter().map(Node::name).collect::<Vec<_>>().join(",");
        let p_hash_names = || {
            let entries = self.xcs.p_hash_at.present();
            let named: Vec<_> = entries.map(|(n, p)| format!("{}={p}", n.name())).collect();
            named.join(",")
        };
        let checks: [(&'static str, String, &'static str, bool); 16] = [
            (
                "steps",
                self.steps.to_string(),
                "at most 100000000",
                self.steps <= MAX_STEPS,
            ),
            (
                "eval_steps",
                self.eval_steps.to_string(),
                "1 to 10000000",
                (1..=MAX_EVAL_STEPS).contains(&self.eval_steps),
            ),
            (
                "reward",
                self.reward.to_string(),
                "in (0, 10000]",
                self.reward > 0.0 && self.reward <= 10_000.0,
            ),
            (
                "penalty",
                self.penalty.to_string(),
                "in [0, 30000]",
                (0.0..=30_000.0).contains(&self.penalty),
            ),
            (
                "shaping_threshold",
                self.shaping.threshold.to_string(),
                "in [0, 1]",
                unit(self.shaping.threshold),
            ),
            (
                "shaping_window",
                self.shaping.window.to_string(),
                "1 to 1000000",
                (1..=1_000_000).contains(&self.shaping.window),
            ),
            (
                "shaping_cap",
                self.shaping.cap.to_string(),
                "at least 1 (0 would leave the level phases out)",
                self.shaping.cap >= 1,
            ),
            (
                "trainer_random",
                self.trainer_random.to_string(),
                "in [0, 1]",
                unit(self.trainer_random.into()),
            ),
            (
                "window",
                self.window.to_string(),
                "at least 1",
                self.window >= 1,
            ),
            (
                "curve_every",
                self.curve_every.to_string(),
                "at least 1",
                self.curve_every >= 1,
            ),
            (
                "xcs_nodes",
                names(),
                "none for the monolithic baseline",
                xcs_count <= XCS_NODES && (self.mode != TrainMode::Monolithic || xcs_count == 0),
            ),
            (
                "xcs_population",
                self.xcs.params.max_population.to_string(),
                "1 to 4000",
                (1..=XCS_MAX_POPULATION).contains(&self.xcs.params.max_population),
            ),
            (
                "xcs_p_hash",
                p_hash_names(),
                "in [0, 1], at nodes on XCS",
                self.xcs
                    .p_hash_at
                    .present()
                    .all(|(node, p)| unit(f64::from(p)) && xcs.contains(node)),
            ),
            (
                "reward_at",
                self.reward_at.name().to_string(),
                "teacher for modular shaping, a teacher's schedule",
                !(self.mode == TrainMode::Modular && self.reward_at == Feedback::EpisodeEnd),
            ),
            (
                "cycle_cost",
                self.cycle_cost.to_string(),
                "in [0, 1000], and 0 unless --reward-at episode-end (the teacher's \
                 reward has no cost)",
                (0.0..=1000.0).contains(&self.cycle_cost)
                    && (self.cycle_cost == 0.0 || self.reward_at == Feedback::EpisodeEnd),
            ),
            (
                // A cycle's reward of 0 reads as no verdict (Controller::settle).
                "penalty",
                self.penalty.to_string(),
                "above 0 when an XCS node takes the trainer's reward (any in modular \
                 shaping, FINAL in holistic training): a penalty of 0 reads as no verdict",
                self.penalty > 0.0
                    || self.reward_at == Feedback::EpisodeEnd
                    || match self.mode {
                        TrainMode::Modular => xcs_count == 0,
                        TrainMode::Holistic => !xcs.contains(Node::Final),
                        TrainMode::Monolithic => true,
                    },
            ),
        ];
        if let Some((field, value, range, _)) = checks.into_iter().find(|(.., ok)| !ok) {
            return Err(TrainError::Config(TrainConfigError {
                field,
                value,
                range,
            }));
        }
        self.world.validate().map_err(WorldError::Config)?;
        Ok(())
    }

    /// A run of `mode` for `steps` cycles seeded `seed` with every other
    /// setting at its default: the paper map, the goal and the lair moved and
    /// generated maps mixed in while something learns, a shaping cap of a
    /// quarter of the steps (at least 1). Every node runs its classifier
    /// system (the engine's plain configuration); the command's and
    /// [`TrainOptions::for_mode`](crate::session::TrainOptions::for_mode)'s
    /// defaults put the mode's [`TrainMode::xcs_nodes`] on XCS.
    pub fn new(mode: TrainMode, steps: u64, seed: u64) -> Self {
        Self {
            mode,
            inputs: Inputs::Needed,
            wiring: Wiring::Raw,
            steps,
            seed,
            map: Map::paper(),
            map_name: PAPER_MAP_NAME.into(),
            variation: Variation {
                maps: Vec::new(),
                relocate: true,
                random_maps: true,
            },
            world: WorldConfig::default(),
            reward: defaults::REWARD,
            penalty: mode.penalty(),
            shaping: Shaping {
                threshold: defaults::SHAPING_THRESHOLD,
                window: defaults::SHAPING_WINDOW,
                cap: (steps / 4).max(1),
            },
            trainer_random: defaults::TRAINER_RANDOM,
            window: defaults::WINDOW,
            eval_steps: defaults::EVAL_STEPS,
            curve_every: (steps / defaults::CURVE_POINTS).max(1),
            xcs: XcsNodes::NONE,
            reward_at: Feedback::Teacher,
            cycle_cost: 0.0,
        }
    }
}

/// A correct count over a number of cycles, `null` in JSON when nothing was counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Cycles counted.
    pub count: u64,
    /// Of them, correct.
    pub correct: u64,
}

impl Tally {
    /// Adds one cycle.
    pub fn add(&mut self, correct: bool) {
        self.count += 1;
        self.correct += correct as u64;
    }

    /// Correct over counted; `None` when nothing was counted.
    pub fn ratio(&self) -> Option<f64> {
        (self.count > 0).then(|| self.correct as f64 / self.count as f64)
    }
}

impl serde::Serialize for Tally {
    fn serialize<Ser: serde::Serializer>(&self, serializer: Ser) -> Result<Ser::Ok, Ser::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("Tally", 2)?;
        s.serialize_field("ratio", &self.ratio())?;
        s.serialize_field("count", &self.count)?;
        s.end()
    }
}

/// Per node, keyed by the node's name in JSON.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerNode<T>(pub NodeMap<T>);

impl<T: serde::Serialize> serde::Serialize for PerNode<T> {
    fn serialize<Ser: serde::Serializer>(&self, serializer: Ser) -> Result<Ser::Ok, Ser::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(NODES))?;
        for (node, value) in self.0.iter() {
            map.serialize_entry(node.name(), value)?;
        }
        map.end()
    }
}

/// What one phase achieved.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PhaseReport {
    /// Phase name.
    pub name: String,
    /// Cycles in the phase.
    pub steps: u64,
    /// Who moved the robot.
    pub driver: Driver,
    /// Where the reward entered.
    pub reward: RewardAt,
    /// The nodes that learned in the phase.
    pub learning: Vec<&'static str>,
    /// Correct-move ratio of the controller's own moves since the start of
    /// training, at the end of the phase.
    pub cumulative_ratio: f64,
    /// The same over the last window of moves at the end of the phase.
    pub window_ratio: f64,
    /// Correct-move ratio of the controller frozen after the phase, in the
    /// evaluation world.
    pub exploit_ratio: f64,
    /// Each system's own ratio in the phase (its output against the
    /// teacher's answer for its behaviour).
    pub node_ratios: PerNode<Tally>,
    /// Each system's own ratio in the frozen evaluation after the phase.
    pub node_exploit_ratios: PerNode<Tally>,
    /// For a shaped system: the phase's cycle at which it reached the
    /// threshold and froze (`null` if it reached the cap first).
    pub frozen_at: PerNode<Option<u64>>,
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
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Evaluation {
    /// Cycles run and correct moves.
    pub moves: Tally,
    /// Objects caught.
    pub catches: u64,
    /// Episodes in which the object was lost.
    pub losses: u64,
    /// The task figures of the cycles run.
    pub task: TaskFigures,
    /// Per node, its own signal over the cycles it posted.
    pub nodes: NodeMap<Tally>,
    /// Fixed-point saturations and rounding losses during the evaluation,
    /// summed over the systems (a frozen cycle still computes bids: every
    /// rule's once when a system sorts them, then the winners').
    pub arith: Arith,
}

/// The arithmetic counters of `stats`, summed over the nodes.
pub fn total_arith(stats: &NodeMap<Stats>) -> Arith {
    stats
        .values()
        .iter()
        .fold(Arith::default(), |sum, s| Arith {
            saturations: sum.saturations.saturating_add(s.arith.saturations),
            rounding_losses: sum.rounding_losses.saturating_add(s.arith.rounding_losses),
        })
}

impl Evaluation {
    /// Correct moves over all moves (0 for none).
    pub fn ratio(&self) -> f64 {
        self.moves.ratio().unwrap_or(0.0)
    }

    /// Cycles run.
    pub fn steps(&self) -> u64 {
        self.moves.count
    }

    /// This evaluation and `other` counted together.
    pub fn merged(&self, other: &Evaluation) -> Evaluation {
        let add = |a: Tally, b: Tally| Tally {
            count: a.count + b.count,
            correct: a.correct + b.correct,
        };
        Evaluation {
            moves: add(self.moves, other.moves),
            catches: self.catches + other.catches,
            losses: self.losses + other.losses,
            task: self.task.merged(&other.task),
            nodes: NodeMap::from_fn(|node| add(self.nodes[node], other.nodes[node])),
            arith: Arith {
                saturations: self.arith.saturations + other.arith.saturations,
                rounding_losses: self.arith.rounding_losses + other.arith.rounding_losses,
            },
        }
    }
}

/// What the teacher says about one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Judgement {
    /// The controller's own move is correct.
    pub whole: bool,
    /// Each system's own output is correct (`None`: the controller has no such system).
    pub own: NodeMap<Option<bool>>,
    /// Each system's greedy answer is correct (see [`teacher::greedy_correct`]).
    pub greedy: NodeMap<Option<bool>>,
}

/// The teacher's verdict on the controller's move `trace.action` and on
/// every system's message.
pub fn judge(percept: &Percept, trace: &Trace) -> Judgement {
    Judgement {
        whole: teacher::correct_move(percept).accepts(trace.action),
        own: teacher::own_correct(percept, trace),
        greedy: teacher::greedy_correct(percept, trace),
    }
}

/// Why training or evaluation stopped.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A field of the configuration out of its range.
    #[error(transparent)]
    Config(#[from] TrainConfigError),
    /// The world could not be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A classifier system refused an input (a bug: the widths are fixed).
    #[error("classifier system: {0}")]
    Engine(#[from] lcs_nostd::Error),
    /// The trainee failed: a device behind a link, say.
    #[error(transparent)]
    Trainee(Box<dyn std::error::Error + Send + Sync>),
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
    evaluate_cycles(controller, map, world, seed, steps, |w, cycle| {
        visit(w, cycle.map(|c| c.event));
        true
    })
}

/// One frozen cycle, as [`evaluate_cycles`] shows it.
#[derive(Clone, Copy, Debug)]
pub struct EvalCycle<'a> {
    /// What the robot sensed.
    pub percept: &'a Percept,
    /// What the controller decided; `trace.action` is the move the world executed.
    pub trace: &'a Trace,
    /// The teacher's verdict on the controller's move and its systems.
    pub judgement: &'a Judgement,
    /// How the cycle ended.
    pub event: Event,
}

/// [`evaluate`], showing `visit` every cycle in full: what was sensed,
/// decided and judged (`None` before the first cycle), and stopping early
/// once it returns `false`.
pub fn evaluate_cycles<S: Strength, C: Controller<S>>(
    controller: &mut C,
    map: &Map,
    world: &WorldConfig,
    seed: u64,
    steps: u64,
    mut visit: impl FnMut(&World, Option<&EvalCycle>) -> bool,
) -> Result<Evaluation, TrainError> {
    let mut world = World::new(map.clone(), *world, seed)?;
    let mut eval = Evaluation::default();
    let mut task = TaskRecorder::default();
    let before = total_arith(&controller.stats());
    if !visit(&world, None) {
        return Ok(eval);
    }
    // Each episode starts with no internal state (`Params::memory`), the
    // first one too, as in training.
    controller.end_episode();
    for _ in 0..steps {
        let percept = world.percept();
        let trace = controller.decide(&percept, &Plan::FROZEN)?;
        let judgement = judge(&percept, &trace);
        eval.moves.add(judgement.whole);
        for (node, tally) in eval.nodes.iter_mut() {
            if let Some(correct) = judgement.own[node] {
                tally.add(correct);
            }
        }
        let event = world.apply(trace.action);
        task.observe(&world, event);
        if event != Event::Continue {
            controller.end_episode();
        }
        let cycle = EvalCycle {
            percept: &percept,
            trace: &trace,
            judgement: &judgement,
            event,
        };
        if !visit(&world, Some(&cycle)) {
            break;
        }
    }
    eval.catches = world.counters().catches;
    eval.losses = world.counters().losses;
    eval.task = task.figures();
    let after = total_arith(&controller.stats());
    eval.arith = Arith {
        saturations: after.saturations - before.saturations,
        rounding_losses: after.rounding_losses - before.rounding_losses,
    };
    Ok(eval)
}

/// The seed of the evaluation worlds: unseen during training.
pub fn evaluation_seed(seed: u64) -> u64 {
    seed ^ 0xE7A1_0000_0000_0001
}

/// The seed of the trainer's random moves.
fn trainer_seed(seed: u64) -> u64 {
    seed ^ 0x7EAC_4E70_0000_0002
}

/// A controller that training can drive: one in this process (any
/// [`Controller`] that can be cloned), or one on a device behind a link
/// ([`crate::link::remote::Remote`]).
pub trait Trainee<S: Strength> {
    /// The frozen copy evaluations run.
    type Frozen: Controller<S> + Clone;
    /// One cycle.
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError>;
    /// The trainer's verdict: `rewards[node]` enters at each learning node,
    /// and the brigade settles the cycle (see [`Controller::settle`]).
    fn settle(&mut self, rewards: &NodeMap<S>) -> Result<(), TrainError>;
    /// Ends an episode in every system.
    fn end_episode(&mut self) -> Result<(), TrainError>;
    /// A copy to evaluate frozen; this controller is left as it is.
    fn frozen(&mut self) -> Result<Self::Frozen, TrainError>;
    /// Per-node counters (saturations and rounding losses among them).
    fn stats(&mut self) -> Result<NodeMap<Stats>, TrainError>;
}

impl<S: Strength, C: Controller<S> + Clone> Trainee<S> for C {
    type Frozen = C;
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError> {
        Ok(Controller::decide(self, percept, plan)?)
    }
    fn settle(&mut self, rewards: &NodeMap<S>) -> Result<(), TrainError> {
        Controller::settle(self, rewards);
        Ok(())
    }
    fn end_episode(&mut self) -> Result<(), TrainError> {
        Controller::end_episode(self);
        Ok(())
    }
    fn frozen(&mut self) -> Result<C, TrainError> {
        Ok(self.clone())
    }
    fn stats(&mut self) -> Result<NodeMap<Stats>, TrainError> {
        Ok(Controller::stats(self))
    }
}

/// How fast a training run learned, the paper's own aim: the cycle (from
/// cycle 0, over every phase) at which the controller's own-move ratio over
/// the moving window first reaches each of [`Speed::THRESHOLDS`], and its
/// correct-move ratio over the learning phases alone (the paper's
/// cumulative ratio also counts the frozen operation phase, so it grows
/// with `--steps`).
#[derive(Clone, Debug)]
pub struct Speed {
    crossings: Crossings,
    learning: Tally,
}

impl Speed {
    /// The window ratios whose first crossing is reported.
    pub const THRESHOLDS: [f64; 2] = [0.95, 0.99];

    /// Nothing seen yet, over windows of `window` moves.
    pub fn new(window: usize) -> Self {
        Self {
            crossings: Crossings::new(window, &Self::THRESHOLDS, Better::Higher),
            learning: Tally::default(),
        }
    }

    /// Counts one cycle of [`train`].
    pub fn observe(&mut self, seen: &Observation) {
        self.crossings.push(seen.step, seen.judgement.whole.into());
        if !seen.phase.learning.is_empty() {
            self.learning.add(seen.judgement.whole);
        }
    }

    /// Per threshold, the cycle at which the window first reached it.
    pub fn cycles_to(&self) -> [Option<u64>; 2] {
        std::array::from_fn(|i| self.crossings.reached()[i])
    }

    /// Correct moves over the learning phases' cycles (`None` with none).
    pub fn learning_ratio(&self) -> Option<f64> {
        self.learning.ratio()
    }
}

/// One training cycle, as [`train`] reports it.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Cycles so far, this one included.
    pub step: u64,
    /// The phase.
    pub phase: &'a Phase,
    /// What the robot sensed.
    pub percept: &'a Percept,
    /// What the controller decided; `trace.action` is the judged move.
    pub trace: &'a Trace,
    /// The move the world executed (the teacher's while it drives).
    pub executed: Move,
    /// The teacher's verdict on the controller's move and its systems.
    pub judgement: &'a Judgement,
    /// Correct moves over all moves since the start.
    pub cumulative: f64,
}

/// The rewards of a cycle for `phase`: reward or penalty at each learning
/// node on its own signal, or at `FINAL` on the whole move.
fn rewards<S: Strength>(
    phase: &Phase,
    plan: &Plan,
    judgement: &Judgement,
    reward: S,
    penalty: S,
) -> NodeMap<S> {
    let pay = |correct: bool| if correct { reward } else { penalty };
    let mut out = NodeMap::splat(S::ZERO);
    match phase.reward {
        RewardAt::Nowhere | RewardAt::Episode => {}
        RewardAt::Final => out[Node::Final] = pay(judgement.whole),
        RewardAt::Own => {
            for node in plan.learning.iter() {
                if let Some(correct) = judgement.own[node] {
                    out[node] = pay(correct);
                }
            }
        }
    }
    out
}

/// What a cycle's consequence pays under [`Feedback::EpisodeEnd`], at the
/// final action: `catch` for a catch of an object not lost, `escape` for
/// the lair reached after a loss, `loss` (negative) in the cycle the object
/// is lost, nothing for a catch of a lost object (a loss, already paid) or
/// a timeout; every cycle also pays `cost` (negative). `was_lost` is the
/// percept's before the cycle, `lost_now` the world's after it.
pub fn consequence(
    event: Event,
    (was_lost, lost_now): (bool, bool),
    [catch, escape, loss, cost]: [f32; 4],
) -> f32 {
    let outcome = match event {
        Event::Caught if !was_lost => catch,
        Event::Escaped => escape,
        Event::Continue if !was_lost && lost_now => loss,
        Event::Caught | Event::Continue | Event::Timeout => 0.0,
    };
    outcome + cost
}

/// Trains `trainee` on `config`'s schedule; `observe` sees every cycle.
pub fn train<S: Strength, T: Trainee<S>>(
    trainee: &mut T,
    config: &TrainConfig,
    observe: impl FnMut(&Observation),
) -> Result<Vec<PhaseReport>, TrainError> {
    train_phases(trainee, config, observe, |_, _| Ok(()))
}

/// [`train`], showing `phase_end` each phase's report and the frozen copy
/// its evaluation ran, as the phase left the controller (a checkpoint).
///
/// # Errors
///
/// As [`train`], and what `phase_end` returns.
pub fn train_phases<S: Strength, T: Trainee<S>>(
    trainee: &mut T,
    config: &TrainConfig,
    mut observe: impl FnMut(&Observation),
    mut phase_end: impl FnMut(&PhaseReport, &T::Frozen) -> Result<(), TrainError>,
) -> Result<Vec<PhaseReport>, TrainError> {
    config.validate()?;
    let mut world = World::varying(
        config.map.clone(),
        config.variation.clone(),
        config.world,
        config.seed,
    )?;
    let reward = S::from_f32(config.reward);
    let penalty = S::from_f32(-config.penalty);
    // A catch pays `reward`, the lair after a loss half of it.
    let consequences = [
        config.reward,
        config.reward / 2.0,
        -config.penalty,
        -config.cycle_cost,
    ];
    let (mut step, mut moves) = (0u64, Tally::default());
    let mut window = Window::new(config.window);
    let mut reports = Vec::new();
    let mut trainer = Xoshiro128::from_u64(trainer_seed(config.seed));
    for phase in schedule(config.mode, config.reward_at) {
        // The world varies while something learns; a shaped controller
        // operates in the --map world.
        world.set_varying(!phase.learning.is_empty());
        let remaining = config.steps - step;
        let budget = match phase.until {
            Until::Shaped => config.shaping.cap.min(remaining),
            Until::Rest => remaining,
        };
        let before = world.counters();
        let mut curve = Vec::new();
        let mut plan = Plan::learning(phase.learning);
        let mut own_windows = NodeMap::from_fn(|_| Window::new(config.shaping.window));
        let mut frozen_at = NodeMap::splat(None);
        let mut node_ratios = NodeMap::splat(Tally::default());
        let mut steps = 0;
        while steps < budget {
            if phase.until == Until::Shaped && plan.learning.is_empty() {
                break;
            }
            let percept = world.percept();
            let trace = trainee.decide(&percept, &plan)?;
            let judgement = judge(&percept, &trace);
            let after_the_world = phase.reward == RewardAt::Episode;
            if !after_the_world {
                trainee.settle(&rewards(phase, &plan, &judgement, reward, penalty))?;
            }
            let executed = match phase.driver {
                Driver::Teacher if trainer.chance(config.trainer_random) => {
                    random_move(&mut trainer)
                }
                Driver::Teacher => teacher::correct_move(&percept).first(),
                Driver::Controller => trace.action,
            };
            let event = world.apply(executed);
            if after_the_world {
                let lost = (percept.lost, world.percept().lost);
                let mut paid = NodeMap::splat(S::ZERO);
                paid[Node::Final] = S::from_f32(consequence(event, lost, consequences));
                trainee.settle(&paid)?;
            }
            if event != Event::Continue {
                trainee.end_episode()?;
            }
            steps += 1;
            step += 1;
            moves.add(judgement.whole);
            window.push(judgement.whole.into());
            for node in Node::ALL {
                let Some(correct) = judgement.own[node] else {
                    continue;
                };
                node_ratios[node].add(correct);
                if phase.until == Until::Shaped && plan.learning.contains(node) {
                    let own = &mut own_windows[node];
                    own.push((judgement.greedy[node] == Some(true)).into());
                    if own.is_full() && own.mean() >= config.shaping.threshold {
                        plan.learning.remove(node);
                        frozen_at[node] = Some(steps);
                    }
                }
            }
            let cumulative = moves.ratio().unwrap_or(0.0);
            if step.is_multiple_of(config.curve_every.max(1)) {
                curve.push(CurvePoint {
                    step,
                    cumulative,
                    window: window.mean(),
                });
            }
            observe(&Observation {
                step,
                phase,
                percept: &percept,
                trace: &trace,
                executed,
                judgement: &judgement,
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
            driver: phase.driver,
            reward: phase.reward,
            learning: phase.learning.iter().map(|n| n.name()).collect(),
            cumulative_ratio: moves.ratio().unwrap_or(0.0),
            window_ratio: window.mean(),
            exploit_ratio: eval.ratio(),
            node_ratios: PerNode(node_ratios),
            node_exploit_ratios: PerNode(eval.nodes),
            frozen_at: PerNode(frozen_at),
            evaluation: eval,
            catches: world.counters().catches - before.catches,
            losses: world.counters().losses - before.losses,
            curve,
        });
        if let Some(report) = reports.last() {
            phase_end(report, &frozen)?;
        }
    }
    Ok(reports)
}

/// The hierarchy as trained and shipped, of the robot's capacities
/// ([`lcs_nostd::robot::CAPACITIES`]).
pub type RobotHierarchy<S> = lcs_nostd::robot::Hierarchy<S>;

/// The most nodes XCS may run in a hierarchy ([`XcsNodes`]): all five; and
/// each XCS node's macro-classifier slots. The device's with XCS nodes
/// holds the same, so that both decide alike.
pub use lcs_nostd::robot::{XcsHierarchy, XCS_NODES, XCS_SLOTS};

// The messages of `TrainConfig::validate` name these bounds.
const _: () = assert!(XCS_NODES == 5 && XCS_MAX_POPULATION == 4000);

/// The most micro-classifiers `--xcs-population` may give an XCS node:
/// twice its slots, since a population of `N` micro-classifiers holds far
/// fewer distinct rules (raw `AVOID`'s 4,000 hold 800-1,000); when every
/// slot is taken, XCS deletes before it inserts.
pub const XCS_MAX_POPULATION: u32 = 2 * XCS_SLOTS as u32;

/// An [`XcsHierarchy`] on the heap (its five learners' slots take
/// 440 KB with I16F16 strengths, 645 KB with f64, however many run: too
/// much to move around the stack); on a device, the link firmware built
/// with the feature `xcs` holds one. It derefs to the hierarchy.
#[derive(Clone, Debug)]
pub struct RobotXcsHierarchy<S: Strength>(pub Box<XcsHierarchy<S>>);

impl<S: Strength> RobotXcsHierarchy<S> {
    /// The hierarchy [`lcs_nostd::robot::Hierarchy::new`] builds, with
    /// `xcs.nodes` on XCS ([`lcs_nostd::robot::Hierarchy::use_xcs`], seeded
    /// `seed`).
    ///
    /// # Errors
    ///
    /// What either refuses.
    pub fn new(
        params: lcs_nostd::Params,
        seed: u64,
        inputs: Inputs,
        wiring: Wiring,
        xcs: &XcsNodes,
    ) -> Result<Self, lcs_nostd::Error> {
        let mut robot = Box::new(XcsHierarchy::new(params, seed, inputs, wiring)?);
        robot.use_xcs_with(
            xcs.nodes,
            |node| xcs.params_at(node),
            xcs.pass_through,
            seed,
        )?;
        Ok(Self(robot))
    }
}

impl<S: Strength> std::ops::Deref for RobotXcsHierarchy<S> {
    type Target = XcsHierarchy<S>;
    fn deref(&self) -> &XcsHierarchy<S> {
        &self.0
    }
}

impl<S: Strength> std::ops::DerefMut for RobotXcsHierarchy<S> {
    fn deref_mut(&mut self) -> &mut XcsHierarchy<S> {
        &mut self.0
    }
}

impl<S: Strength> Controller<S> for RobotXcsHierarchy<S> {
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, lcs_nostd::Error> {
        Controller::decide(&mut *self.0, percept, plan)
    }
    fn settle(&mut self, rewards: &NodeMap<S>) {
        Controller::settle(&mut *self.0, rewards);
    }
    fn end_episode(&mut self) {
        Controller::end_episode(&mut *self.0);
    }
    fn stats(&self) -> NodeMap<Stats> {
        Controller::stats(&*self.0)
    }
}

/// The hierarchy's nodes that run Wilson's XCS instead of their classifier
/// systems ([`lcs_nostd::robot::Hierarchy::use_xcs`]), and XCS's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct XcsNodes {
    /// The nodes (none: every node on its classifier system).
    pub nodes: NodeSet,
    /// XCS's parameters at every such node, but for `p_hash_at`.
    pub params: XcsParams,
    /// `P#` at the nodes where it is not `params.p_hash`
    /// ([`lcs_nostd::robot::XcsSetup::params_at`]).
    pub p_hash_at: NodeMap<Option<f32>>,
    /// Whether a node that posts a move may take a field of the move on
    /// its list ([`lcs_nostd::robot::PassThrough`]; raw `AVOID`).
    pub pass_through: bool,
}

impl XcsNodes {
    /// No node on XCS, and the parameters a node gets:
    /// [`lcs_nostd::robot::NODE_XCS_PARAMS`] (Butz and Wilson's ways with
    /// N = 4,000 and no action-set subsumption). XCSF's ways (the
    /// multiplexer's defaults, `train::trials::xcs_mux_params`) did not
    /// help here: `--xcs-nodes avoid,final --shaping-threshold 1`, seeds
    /// 1-10, frozen ratio 0.912 with them against 0.918 (docs/peers.md).
    pub const NONE: XcsNodes = XcsNodes {
        nodes: NodeSet::EMPTY,
        params: lcs_nostd::robot::NODE_XCS_PARAMS,
        p_hash_at: NodeMap::splat(None),
        pass_through: true,
    };

    /// XCS's parameters at `node`, as a device takes them.
    pub fn params_at(&self, node: Node) -> XcsParams {
        self.setup(lcs_nostd::robot::XcsPayoff::Verdict)
            .params_at(node)
    }

    /// The device's configuration of these nodes, learning from `payoff`.
    fn setup(&self, payoff: lcs_nostd::robot::XcsPayoff) -> lcs_nostd::robot::XcsSetup {
        lcs_nostd::robot::XcsSetup {
            nodes: self.nodes,
            params: self.params,
            p_hash_at: self.p_hash_at,
            pass_through: self.pass_through,
            payoff,
        }
    }
}

impl TrainConfig {
    /// The XCS nodes as a device is configured with them: multi-step from
    /// episode outcomes alone ([`Feedback::EpisodeEnd`]), from verdicts
    /// otherwise.
    pub fn xcs_setup(&self) -> lcs_nostd::robot::XcsSetup {
        let payoff = if self.reward_at == Feedback::EpisodeEnd {
            lcs_nostd::robot::XcsPayoff::Return
        } else {
            lcs_nostd::robot::XcsPayoff::Verdict
        };
        self.xcs.setup(payoff)
    }
}

impl Default for XcsNodes {
    fn default() -> Self {
        Self::NONE
    }
}

/// A device's XCS configuration less how its nodes learn, which a rules
/// file does not keep.
impl From<&lcs_nostd::robot::XcsSetup> for XcsNodes {
    fn from(setup: &lcs_nostd::robot::XcsSetup) -> Self {
        Self {
            nodes: setup.nodes,
            params: setup.params,
            p_hash_at: setup.p_hash_at,
            pass_through: setup.pass_through,
        }
    }
}

/// The monolithic baseline, with as many classifiers as the whole hierarchy.
pub type RobotMonolithic<S> = lcs_nostd::robot::Monolithic<S, { lcs_nostd::robot::TOTAL_RULES }>;

/// The shipped parameters for the robot's classifier systems (they live with
/// the controller, so the firmware uses the same).
pub use lcs_nostd::robot::robot_params;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_events_that_decide_an_episode_pay() {
        let paid = [1000.0, 500.0, -200.0, -1.0];
        let pay = |event, lost| consequence(event, lost, paid);
        assert_eq!(pay(Event::Caught, (false, false)), 999.0);
        // A catch of a lost object is a loss, paid when the object was lost.
        assert_eq!(pay(Event::Caught, (true, false)), -1.0);
        assert_eq!(pay(Event::Escaped, (true, false)), 499.0);
        assert_eq!(pay(Event::Continue, (false, true)), -201.0);
        assert_eq!(pay(Event::Continue, (true, true)), -1.0);
        assert_eq!(pay(Event::Continue, (false, false)), -1.0);
        assert_eq!(pay(Event::Timeout, (false, false)), -1.0);
        // One phase, the controller driving; modular shaping refuses it.
        for mode in [TrainMode::Holistic, TrainMode::Monolithic] {
            let phases = schedule(mode, Feedback::EpisodeEnd);
            assert_eq!(phases.len(), 1);
            assert_eq!(phases[0].driver, Driver::Controller);
            assert_eq!(phases[0].reward, RewardAt::Episode);
        }
        let mut config = TrainConfig::new(TrainMode::Modular, 1000, 1);
        config.reward_at = Feedback::EpisodeEnd;
        assert!(config.validate().is_err());
    }

    #[test]
    fn a_configuration_out_of_range_is_refused_naming_its_field() {
        let good = TrainConfig::new(TrainMode::Modular, 1000, 1);
        assert_eq!(good.validate().ok(), Some(()));
        assert_eq!(TrainConfig::new(TrainMode::Modular, 0, 1).shaping.cap, 1);
        let refused = |edit: &dyn Fn(&mut TrainConfig)| {
            let mut config = good.clone();
            edit(&mut config);
            match config.validate() {
                Err(TrainError::Config(e)) => e.to_string(),
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(
            refused(&|c| c.reward = f32::NAN),
            "reward NaN: must be in (0, 10000]"
        );
        assert_eq!(
            refused(&|c| c.trainer_random = 1.1),
            "trainer_random 1.1: must be in [0, 1]"
        );
        assert!(refused(&|c| c.shaping.cap = 0).starts_with("shaping_cap 0: must be at least 1"));
        assert_eq!(
            refused(&|c| c.steps = MAX_STEPS + 1),
            "steps 100000001: must be at most 100000000"
        );
        let mut world = good.clone();
        world.world.episode_limit = 0;
        assert!(matches!(world.validate(), Err(TrainError::World(_))));
    }
}
