//! Timings of the default command's controller on the M4F board, with
//! I16F16 strengths: the robot hierarchy with `AVOID` and `FINAL` on
//! Wilson's XCS, as the link firmware built with the feature `xcs` holds it
//! (`lcs_nostd::robot::XcsHierarchy`: 5 x 32 classifiers and five XCS
//! nodes of 2,000 slots, about 430 KB of statics, so `mps2-an386` only),
//! with the host's XCS parameters (`lcs_nostd::robot::NODE_XCS_PARAMS`,
//! N = 4,000). On pseudo-random percepts, with a verdict drawn at random
//! at every node (right or wrong in equal parts), after [`WARM_UP`]
//! learning cycles: [`CYCLES`] exploit cycles (`xcs-hierarchy-exploit`:
//! `decide` with [`Plan::FROZEN`]) and [`CYCLES`] learning cycles
//! (`xcs-hierarchy-learn`: `decide` with every node learning, then
//! `settle`, the GAs and their deletions included). Random verdicts keep
//! every rule inaccurate, so both populations fill their 2,000 slots and
//! the learning figure is the dear end of a training's (a trained `FINAL`
//! fills its slots too, `AVOID` about 1,700 of them, and most of their
//! rules are accurate, which keeps the GA and deletion rarer). It last
//! prints both nodes' macro- and micro-classifiers. f32 is left out: its
//! learning cycle can outlast SysTick's 2^24 ticks.

use super::hierarchy::random_percept;
use super::Summary;
use crate::console::{self, text::log};
use crate::ticks::Ticks;
use lcs_nostd::robot::{
    robot_params, Controller, Hierarchy, HierarchySlot, Inputs, Node, NodeMap, NodeSet, Plan,
    Wiring, NODE_XCS_PARAMS, RULES_PER_SYSTEM, XCS_NODES, XCS_SLOTS,
};
use lcs_nostd::{Strength, Xoshiro128};
use static_cell::ConstStaticCell;

/// The hierarchy of the link firmware built with the feature `xcs`.
type Robot = Hierarchy<crate::Number, RULES_PER_SYSTEM, XCS_SLOTS, XCS_NODES>;
/// Its room in a static.
type Slot = HierarchySlot<crate::Number, RULES_PER_SYSTEM, XCS_SLOTS, XCS_NODES>;

/// Learning cycles before any is timed: after them both XCS nodes hold
/// 2,000 macro-classifiers, every slot.
pub const WARM_UP: u32 = 3000;

/// Cycles measured of each kind.
pub const CYCLES: u32 = 100;

/// The nodes on XCS: the default command's.
const XCS_AT: [Node; 2] = [Node::Avoid, Node::Final];

/// Builds the hierarchy in place in static memory, trains it for
/// [`WARM_UP`] cycles and prints the timings of exploit and learning cycles
/// (see the module docs). Exits with failure if the hierarchy cannot be
/// built or a cycle fails.
pub fn report_xcs_hierarchy(ticks: &mut Ticks) {
    #[unsafe(link_section = ".bss.xcs_hierarchy")]
    static SLOT: ConstStaticCell<Slot> = ConstStaticCell::new(HierarchySlot::new());
    let Some(slot) = SLOT.try_take() else {
        log(format_args!("the XCS hierarchy was built twice"));
        console::exit(false)
    };
    let Ok(robot) = slot.start(robot_params(), 1, Inputs::default(), Wiring::default()) else {
        log(format_args!("bad hierarchy configuration"));
        console::exit(false)
    };
    if robot
        .use_xcs(NodeSet::of(&XCS_AT), NODE_XCS_PARAMS, true, 1)
        .is_err()
    {
        log(format_args!("bad XCS configuration"));
        console::exit(false)
    }
    let mut rng = Xoshiro128::from_u64(5);
    let (right, wrong) = (
        crate::Number::from_f32(100.0),
        crate::Number::from_f32(-100.0),
    );
    let learning = Plan::learning(&Node::ALL);
    // One learning cycle; whether it failed.
    let learn = |robot: &mut Robot, rng: &mut Xoshiro128| {
        let percept = random_percept(rng);
        let verdicts = rng.next_word();
        let mut rewards = NodeMap::splat(right);
        for (i, (_, reward)) in rewards.iter_mut().enumerate() {
            if verdicts >> i & 1 == 0 {
                *reward = wrong;
            }
        }
        let decided = robot.decide(&percept, &learning);
        if decided.is_ok() {
            robot.settle(&rewards);
        }
        decided.is_err()
    };
    let mut failed = false;
    for _ in 0..WARM_UP {
        failed |= learn(robot, &mut rng);
    }

    let mut exploit = Summary::EMPTY;
    for _ in 0..CYCLES {
        let percept = random_percept(&mut rng);
        exploit.add(ticks.measure(|| {
            failed |= robot.decide(&percept, &Plan::FROZEN).is_err();
        }));
    }
    exploit.print("xcs-hierarchy-exploit");

    let mut all = Summary::EMPTY;
    for _ in 0..CYCLES {
        all.add(ticks.measure(|| failed |= learn(robot, &mut rng)));
    }
    all.print("xcs-hierarchy-learn");
    for node in XCS_AT {
        if let Some(xcs) = robot.xcs_node(node) {
            let learner = xcs.learner();
            log(format_args!(
                "xcs-hierarchy {}: {} macro-classifiers, {} micro-classifiers",
                node.name(),
                learner.classifiers().len(),
                learner.micro_population()
            ));
        }
    }
    if failed {
        log(format_args!("XCS hierarchy cycle failed"));
        console::exit(false)
    }
}
