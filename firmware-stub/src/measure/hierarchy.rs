//! Timings of the robot hierarchy, the controller the link firmware runs
//! (5 x 32 classifiers, [`robot_params`]), on pseudo-random percepts: after
//! [`WARM_UP`] learning cycles, [`CYCLES`] exploit cycles
//! (`hierarchy-exploit`: `decide` with [`Plan::FROZEN`]) and [`CYCLES`]
//! learning cycles (`decide` with every node learning, then `settle` with a
//! reward at every node, the bucket brigade included): `hierarchy-learn` over all of them,
//! and split into cycles in which no node's GA ran (`hierarchy-learn-nga`)
//! and in which at least one did (`hierarchy-learn-ga`; in fact all five at
//! once, see [`CYCLES`]). Then [`CYCLES`] more learning cycles with their
//! two halves timed apart: `hierarchy-decide` (matching, the cover test and
//! covering, the auctions with their bid noise, posting, at all five nodes)
//! and `hierarchy-settle-nga` / `hierarchy-settle-ga` (the payments, the
//! taxes and the bucket brigade, and the GA when it ran). Each figure is
//! min, mean and max over its cycles.

use super::Summary;
use crate::console::{self, text::log};
use crate::ticks::Ticks;
use lcs_nostd::robot::{
    robot_params, Controller, Direction, Hierarchy, HierarchySlot, Inputs, Node, NodeMap, Percept,
    Plan, Wiring,
};
use lcs_nostd::{Strength, Xoshiro128};
use static_cell::ConstStaticCell;

/// The robot hierarchy as the link program runs it.
type Robot = Hierarchy<crate::Number>;

/// Learning cycles of the hierarchy before any is timed.
pub const WARM_UP: u32 = 2000;

/// Hierarchy cycles measured of each kind. Every node learns on every
/// learning cycle, so the five GAs (`ga_period` 10) run together, on every
/// 10th cycle: 250 learning cycles hold 25 such cycles.
pub const CYCLES: u32 = 250;

/// A pseudo-random percept: uniform bearings, a sparse obstacle ring (the AND
/// of two random bytes), an emergency one time in four and, within it, a lost
/// object one time in two (the lost radius lies inside the emergency radius).
pub(super) fn random_percept(rng: &mut Xoshiro128) -> Percept {
    let word = rng.next_word();
    let emergency = (word >> 24) & 3 == 0;
    Percept {
        object: Direction::wrapping(word as u8),
        lair: Direction::wrapping((word >> 3) as u8),
        obstacles: (word >> 8) as u8 & (word >> 16) as u8,
        emergency,
        lost: emergency && (word >> 26) & 1 == 1,
    }
}

/// GA runs so far, summed over the hierarchy's nodes.
fn ga_runs(robot: &Robot) -> u32 {
    robot
        .stats()
        .values()
        .iter()
        .map(|stats| stats.ga_runs)
        .sum()
}

/// Builds the robot hierarchy in place in static memory, trains it for
/// [`WARM_UP`] cycles and prints the timings of exploit and learning cycles
/// (see the module docs). Exits with failure if the hierarchy cannot be
/// built or a cycle fails.
pub fn report_hierarchy(ticks: &mut Ticks) {
    // All zero bytes, so in .bss: built in place, never on the stack (the
    // micro:bit's 16 KiB hold it once, next to the self-test system).
    #[unsafe(link_section = ".bss.hierarchy")]
    static SLOT: ConstStaticCell<HierarchySlot<crate::Number>> =
        ConstStaticCell::new(HierarchySlot::new());
    let Some(slot) = SLOT.try_take() else {
        log(format_args!("the hierarchy was built twice"));
        console::exit(false)
    };
    let Ok(robot) = slot.start(robot_params(), 1, Inputs::default(), Wiring::default()) else {
        log(format_args!("bad hierarchy configuration"));
        console::exit(false)
    };
    let mut rng = Xoshiro128::from_u64(3);
    let reward = crate::Number::from_f32(100.0);
    let learning = Plan::learning(&Node::ALL);
    let mut failed = false;
    let mut learn = |robot: &mut Robot, percept: &Percept| match robot.decide(percept, &learning) {
        Ok(_) => robot.settle(&NodeMap::splat(reward)),
        Err(_) => failed = true,
    };
    for _ in 0..WARM_UP {
        let percept = random_percept(&mut rng);
        learn(robot, &percept);
    }

    let mut exploit = Summary::EMPTY;
    let mut exploit_failed = false;
    for _ in 0..CYCLES {
        let percept = random_percept(&mut rng);
        exploit.add(ticks.measure(|| {
            exploit_failed |= robot.decide(&percept, &Plan::FROZEN).is_err();
        }));
    }
    exploit.print("hierarchy-exploit");

    let mut all = Summary::EMPTY;
    let mut no_ga = Summary::EMPTY;
    let mut with_ga = Summary::EMPTY;
    for _ in 0..CYCLES {
        let percept = random_percept(&mut rng);
        let before = ga_runs(robot);
        let spent = ticks.measure(|| learn(robot, &percept));
        all.add(spent);
        if ga_runs(robot) == before {
            no_ga.add(spent);
        } else {
            with_ga.add(spent);
        }
    }
    all.print("hierarchy-learn");
    no_ga.print("hierarchy-learn-nga");
    with_ga.print("hierarchy-learn-ga");

    let mut decide = Summary::EMPTY;
    let mut settle_no_ga = Summary::EMPTY;
    let mut settle_with_ga = Summary::EMPTY;
    for _ in 0..CYCLES {
        let percept = random_percept(&mut rng);
        decide.add(ticks.measure(|| {
            failed |= robot.decide(&percept, &learning).is_err();
        }));
        let before = ga_runs(robot);
        let spent = ticks.measure(|| robot.settle(&NodeMap::splat(reward)));
        if ga_runs(robot) == before {
            settle_no_ga.add(spent);
        } else {
            settle_with_ga.add(spent);
        }
    }
    decide.print("hierarchy-decide");
    settle_no_ga.print("hierarchy-settle-nga");
    settle_with_ga.print("hierarchy-settle-ga");
    if failed || exploit_failed {
        log(format_args!("hierarchy cycle failed"));
        console::exit(false)
    }
}
