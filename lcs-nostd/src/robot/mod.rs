//! The paper's robot controller: detectors and effectors, the wiring of the
//! five-system hierarchy, the hierarchy itself and the monolithic baseline,
//! all `no_std` so they run on the target.

mod controller;
pub mod direction;
mod hierarchy;
mod monolithic;
mod node;
mod percept;
pub mod wiring;
mod xcs_node;

pub use controller::{Controller, Inputs, Plan, Trace, Wiring};
pub use direction::{Direction, InvalidDirection};
pub use hierarchy::{
    Hierarchy, HierarchyRules, HierarchySlot, XcsHierarchy, RULES_PER_SYSTEM, XCS_NODES, XCS_SLOTS,
};
pub use monolithic::Monolithic;
pub use node::{Node, NodeMap, NodeSet, NODES};
pub use percept::{Move, Percept, MOVE_BITS, PERCEPT_BITS};
pub use wiring::{ahead_ring, source_of, tagged, Source, WIDEST_BITS};
pub use xcs_node::{PassThrough, XcsNode, XcsPayoff, XcsSetup, NODE_XCS_PARAMS, XCS_PAYOFF};

use crate::params::{Credit, Params};

/// The robot's capacities: the defaults of [`Hierarchy`],
/// [`HierarchyRules`] and the protocol's `Device`, and what a device reports.
pub const CAPACITIES: NodeMap<usize> = NodeMap::splat(RULES_PER_SYSTEM);

/// The classifiers of the whole hierarchy (the monolithic baseline's size).
pub const TOTAL_RULES: usize = RULES_PER_SYSTEM * NODES;

/// The most postcard bytes one of the robot's classifiers takes: its
/// conditions and its action, two varints each of at most
/// [`WIDEST_BITS`] bits (7 bits a byte), and a strength of at most 8
/// bytes (`f64`).
const MAX_CLASSIFIER_BYTES: usize =
    (crate::classifier::MAX_CONDITIONS + 1) * 2 * (WIDEST_BITS as usize).div_ceil(7) + 8;

/// The most bytes of one node's rule base as a snapshot (a device's transfer
/// buffer, a rule store's copy of a node): as large
/// as a rule base of [`RULES_PER_SYSTEM`] classifiers can be (its shape,
/// 4 bytes, and its length, a varint of at most 3). A device of larger
/// capacities refuses a download or upload beyond it (`TooLarge`).
pub const SNAPSHOT_BYTES: usize = 4 + 3 + RULES_PER_SYSTEM * MAX_CLASSIFIER_BYTES;

/// The shipped parameters for the robot's classifier systems.
///
/// The paper's single winner (the brigade then pays one supplier per
/// message), rules that generalise (`#` at 0.33 in covering and the GA,
/// pass-through at 0.33 in actions), new rules at the initial strength (an
/// untested rule must not outbid a proven one in a state that is rarely
/// seen), covering of weak match sets, uniform exploration on a quarter of
/// the learning steps (an overgeneral rule is tried, and penalised, in the
/// rare states where it is wrong; a right rule whose strength decayed is
/// retried), and a niche GA (XCS's niche mutation) every 10 learning steps
/// whose offspring replace the weakest rules of the whole population.
pub const fn robot_params() -> Params {
    Params {
        credit: Credit::Winner,
        cover_threshold: 0.5,
        dont_care: 0.33,
        pass_through: 0.33,
        inherit_strength: false,
        explore_uniform: 0.25,
        ga_period: 10,
        crowding_subpop: 64,
        niche_ga: true,
        mutation: 0.05,
        ..Params::DEFAULT
    }
}

/// The parameters of the hand-worked credit tests: bids a tenth of
/// strength (sigma' = 1), no taxes, no noise, no uniform exploration, no
/// covering of weak match sets, the highest bid wins, no GA within a test.
#[cfg(test)]
pub(crate) fn hand_worked_params(discount: f32) -> Params {
    Params {
        bid_coefficient: 0.1,
        specificity_weight: 0.0,
        bid_noise: 0.0,
        bid_tax: 0.0,
        life_tax: 0.0,
        explore_uniform: 0.0,
        cover_threshold: 0.0,
        selection: crate::params::Selection::HighestBid,
        ga_period: 1_000_000,
        discount,
        ..robot_params()
    }
}
