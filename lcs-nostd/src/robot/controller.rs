//! What every robot controller shares: what a cycle may learn, what it decided, and the [`Controller`] interface.

use super::node::{Node, NodeMap, NodeSet};
use super::percept::{Move, Percept};
use crate::error::Error;
use crate::strength::Strength;
use crate::system::Stats;

/// Which detector bits the level-1 systems read.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Inputs {
    /// Each reads the fields its behaviour needs: `CHASE` the object bearing
    /// and the emergency, `ESCAPE` the lair bearing, `AVOID` the obstacle ring.
    #[default]
    Needed,
    /// Each reads the whole 16-bit detector message and must learn, with `#`,
    /// which bits matter.
    Full,
}

impl Inputs {
    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Inputs::Needed => "needed",
            Inputs::Full => "full",
        }
    }
}

/// How the hierarchy's lists are wired: what `AVOID` and `FINAL` read and
/// what `AVOID`'s action means (the other three systems read the same under
/// both; see [`wiring`](super::wiring)).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Wiring {
    /// Every list holds only the detector message (a verbatim slice of it)
    /// and verbatim posts of other systems, and a system's action is the
    /// message it posts: `AVOID` reads the obstacle ring as the detectors
    /// give it and `SELECT`'s move, and posts a move; `FINAL` reads
    /// `SELECT`'s move, `AVOID`'s move and the obstacle ring.
    #[default]
    Raw,
    /// Features computed in Rust (the ablation): `AVOID` reads the ring
    /// rotated into the frame of `SELECT`'s move and posts a turn of it;
    /// `FINAL` reads whether the intended direction is blocked.
    Engineered,
}

impl Wiring {
    /// Both wirings, the default first.
    pub const ALL: [Wiring; 2] = [Wiring::Raw, Wiring::Engineered];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Wiring::Raw => "raw",
            Wiring::Engineered => "engineered",
        }
    }
}

/// Which systems learn on a cycle; the others run frozen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Plan {
    /// The nodes that explore and learn this cycle.
    pub learning: NodeSet,
}

impl Plan {
    /// Everything frozen: the exploit plan.
    pub const FROZEN: Plan = Plan {
        learning: NodeSet::EMPTY,
    };

    /// A plan in which exactly `nodes` learn.
    pub const fn learning(nodes: &[Node]) -> Self {
        Plan {
            learning: NodeSet::of(nodes),
        }
    }
}

/// Everything one cycle decided, for the teacher and for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Trace {
    /// The move message each system posted (`AVOID`'s in world directions);
    /// `None` for a system the controller does not have.
    pub posted: NodeMap<Option<Move>>,
    /// Each system's winning classifier; `None` when no rule matched and it
    /// posted a random message, and always for a node XCS runs (it decides
    /// by its prediction array, not by one classifier).
    pub winners: NodeMap<Option<u16>>,
    /// What each system would have posted exploiting, free of exploration
    /// (see [`Decision::greedy`](crate::Decision::greedy)); `None` when no
    /// rule matched before covering.
    pub greedy: NodeMap<Option<Move>>,
    /// The nodes that learned on this cycle (and so settle it).
    pub learned: NodeSet,
    /// What the effectors do: their decoding of the message the last system posted.
    pub action: Move,
}

impl Trace {
    /// What `node` posted.
    pub fn posted(&self, node: Node) -> Option<Move> {
        self.posted[node]
    }
}

/// A robot controller: the hierarchy or the monolithic baseline.
pub trait Controller<S: Strength> {
    /// One cycle: percept in, every system's message and the move out.
    ///
    /// # Errors
    ///
    /// What a system refuses of the list it is given
    /// ([`ClassifierSystem::cycle`](crate::ClassifierSystem::cycle)).
    /// [`Hierarchy`](super::Hierarchy) and [`Monolithic`](super::Monolithic)
    /// build every list to their systems' shapes, so they do not fail.
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error>;
    /// The trainer's verdict on the last cycle: `rewards[node]` (0 for none,
    /// negative for a penalty) enters at each node that learned, and the
    /// bucket brigade settles the cycle.
    fn settle(&mut self, rewards: &NodeMap<S>);
    /// Ends an episode in every system.
    fn end_episode(&mut self);
    /// Per-node counters (a monolithic controller reports in `Node::Final`'s slot).
    fn stats(&self) -> NodeMap<Stats>;
}
