//! The robot end to end: shaping reaches the paper's behaviour, the judged
//! move is always the controller's own, runs are reproducible, the brigade
//! matters, and saved rules behave like the live ones.

use host_sim::env::teacher;
use host_sim::env::world::{Map, WorldConfig};
use host_sim::train::robot::{
    evaluate, evaluation_seed, judge, robot_params, train, Driver, PhaseReport, RobotHierarchy,
    RobotMonolithic, TrainConfig, TrainMode,
};
use lcs_nostd::robot::{Controller, Inputs, Node, Wiring, NODES};
use lcs_nostd::{Params, Strength, I16F16};

/// The wiring these tests train. The figures they pin (a shaped hierarchy
/// at 0.95 or more after 100,000 steps; each level-1 system frozen before
/// its phase's cap, 50,000 of 200,000 steps) are the engineered wiring's:
/// under the raw one, at 32 rules a system, `AVOID` and `FINAL` reach neither (frozen 0.54-0.74 at
/// 300,000 steps, seeds 1-3). The link test trains raw.
const WIRING: Wiring = Wiring::Engineered;

fn config(mode: TrainMode, steps: u64, seed: u64) -> TrainConfig {
    TrainConfig {
        eval_steps: 5000,
        wiring: WIRING,
        ..TrainConfig::new(mode, steps, seed)
    }
}

fn hierarchy<S: Strength>(seed: u64) -> RobotHierarchy<S> {
    RobotHierarchy::<S>::new(robot_params(), seed, Inputs::Needed, WIRING).unwrap()
}

/// A hierarchy shaped (modular training) for `steps` steps from `seed`, and
/// its phase reports.
fn shaped<S: Strength>(seed: u64, steps: u64) -> (RobotHierarchy<S>, Vec<PhaseReport>) {
    let mut robot = hierarchy::<S>(seed);
    let reports = train(&mut robot, &config(TrainMode::Modular, steps, seed), |_| {}).unwrap();
    (robot, reports)
}

#[test]
fn modular_shaping_learns_the_complex_behaviour() {
    for seed in [1, 2] {
        // 32 rules a system shape in about 40,000 steps: room for it.
        let (_, reports) = shaped::<I16F16>(seed, 100_000);
        let last = reports.last().unwrap();
        // The full run (300,000 steps) reaches 0.99; this one must clearly work.
        assert!(
            last.exploit_ratio >= 0.95,
            "seed {seed}: exploit ratio {}",
            last.exploit_ratio
        );
        assert_eq!(last.name, "operation");
    }
}

#[test]
fn each_system_learns_only_in_its_phase_until_it_is_good() {
    // Phases capped at 50,000 cycles: since the generated maps hold rooms,
    // the engineered AVOID of 32 rules misses 0.99 within 25,000 on seeds
    // 1, 2 and 4, and freezes within 50,000 on each.
    let steps = 200_000;
    let (robot, reports) = shaped::<I16F16>(2, steps);
    assert_eq!(
        reports.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        ["level 1", "level 2", "level 3", "operation"]
    );
    assert_eq!(reports.iter().map(|r| r.steps).sum::<u64>(), steps);
    let stats = robot.stats();
    for (phase, nodes) in [
        (0, &[Node::Chase, Node::Escape, Node::Avoid][..]),
        (1, &[Node::Select]),
        (2, &[Node::Final]),
    ] {
        for &node in nodes {
            // A system learned on exactly the cycles of its phase before it froze.
            let frozen_at = reports[phase].frozen_at.0[node]
                .unwrap_or_else(|| panic!("{} never reached the threshold", node.name()));
            assert_eq!(
                stats[node].learning_steps as u64,
                frozen_at,
                "{}",
                node.name()
            );
        }
    }
    assert_eq!(reports[3].learning, Vec::<&str>::new());
    assert_eq!(reports[0].driver, Driver::Teacher);
    assert_eq!(reports[3].driver, Driver::Controller);
}

/// The paper's ratio counts the controller's own move on every cycle of
/// every phase, even while the trainer drives the robot with other moves.
#[test]
fn the_judged_move_is_always_the_controllers_output() {
    for mode in [
        TrainMode::Modular,
        TrainMode::Holistic,
        TrainMode::Monolithic,
    ] {
        let (mut correct, mut cycles, mut driven_apart) = (0u64, 0u64, 0u64);
        let mut check = |seen: &host_sim::train::robot::Observation| {
            let trace = seen.trace;
            // The controller's output is the message its last system posted,
            // as the effectors decode it.
            assert_eq!(Some(trace.action), trace.posted[Node::Final]);
            let own_move_correct = teacher::correct_move(seen.percept).accepts(trace.action);
            assert_eq!(
                seen.judgement.whole, own_move_correct,
                "{mode:?} step {}",
                seen.step
            );
            assert_eq!(seen.judgement, &judge(seen.percept, trace));
            match seen.phase.driver {
                Driver::Controller => assert_eq!(seen.executed, trace.action),
                Driver::Teacher => driven_apart += (seen.executed != trace.action) as u64,
            }
            cycles += 1;
            correct += own_move_correct as u64;
            assert!((seen.cumulative - correct as f64 / cycles as f64).abs() < 1e-12);
        };
        let reports = match mode {
            TrainMode::Monolithic => {
                let mut robot = RobotMonolithic::<I16F16>::new(robot_params(), 3).unwrap();
                train(&mut robot, &config(mode, 8_000, 3), &mut check).unwrap()
            }
            _ => train(
                &mut hierarchy::<I16F16>(3),
                &config(mode, 8_000, 3),
                &mut check,
            )
            .unwrap(),
        };
        let last = reports.last().unwrap();
        assert_eq!(last.cumulative_ratio, correct as f64 / cycles as f64);
        if mode == TrainMode::Modular {
            // The trainer did move the robot otherwise than the controller said.
            assert!(driven_apart > 1000, "{driven_apart}");
        }
    }
}

#[test]
fn same_seed_same_rules_and_moves() {
    let run = |seed: u64| {
        let (robot, reports) = shaped::<I16F16>(seed, 10_000);
        (robot.rules(), reports.last().unwrap().exploit_ratio)
    };
    let (a, ra) = run(3);
    let (b, rb) = run(3);
    let (c, _) = run(4);
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    assert_ne!(a, c);
    let float = |seed: u64| shaped::<f32>(seed, 10_000).0.rules();
    assert_eq!(float(3), float(3));
}

#[test]
fn frozen_evaluation_changes_nothing() {
    let (mut robot, _) = shaped::<f32>(5, 10_000);
    let mut twin = robot.clone();
    let before = robot.rules();
    let (map, world) = (Map::paper(), WorldConfig::default());
    let eval = |r: &mut RobotHierarchy<f32>| {
        evaluate(r, &map, &world, evaluation_seed(5), 3_000, |_, _| {}).unwrap()
    };
    let first = eval(&mut robot);
    let second = eval(&mut twin);
    assert_eq!(robot.rules(), before);
    // The same controller state gives the same evaluation, move for move.
    assert_eq!(first, second);
}

/// Holistic training rewards only the final action: what reaches level 1
/// comes through the bucket brigade. With it, `CHASE` learns to chase;
/// without it (discount 0) it stays near chance and the whole is worse.
/// Both on holistic training's own tuning.
#[test]
fn the_brigade_carries_the_final_reward_down_to_level_1() {
    let run = |discount: f32| {
        let params = Params {
            discount,
            ..TrainMode::Holistic.params()
        };
        let mut robot = RobotHierarchy::<I16F16>::new(params, 6, Inputs::Needed, WIRING).unwrap();
        let config = config(TrainMode::Holistic, 30_000, 6);
        assert_eq!(config.penalty, 0.0, "holistic's own penalty");
        let reports = train(&mut robot, &config, |_| {}).unwrap();
        let chase = reports[0].node_ratios.0[Node::Chase].ratio().unwrap();
        (chase, reports[0].cumulative_ratio)
    };
    let (chase_with, whole_with) = run(0.71);
    let (chase_without, whole_without) = run(0.0);
    assert!(
        chase_with > chase_without + 0.1,
        "CHASE {chase_with} with the brigade, {chase_without} without"
    );
    assert!(
        whole_with > whole_without + 0.05,
        "whole {whole_with} with the brigade, {whole_without} without"
    );
}

#[test]
fn monolithic_baseline_trains_behind_the_same_interface() {
    let mut robot = RobotMonolithic::<I16F16>::new(robot_params(), 1).unwrap();
    let before = robot.rules();
    let reports = train(
        &mut robot,
        &config(TrainMode::Monolithic, 20_000, 1),
        |_| {},
    )
    .unwrap();
    assert_ne!(robot.rules(), before);
    assert_eq!(reports.len(), 1);
    let stats = robot.stats();
    assert_eq!(stats[Node::Final].learning_steps, 20_000);
    // A system it does not have has no ratio.
    assert_eq!(reports[0].node_ratios.0[Node::Chase].ratio(), None);
    assert_eq!(reports[0].node_ratios.0[Node::Chase].count, 0);
    // While learning it is right far above chance (about 1 move in 16).
    assert!(reports[0].window_ratio > 0.3, "{}", reports[0].window_ratio);
}

mod no_panic {
    use super::*;
    use lcs_nostd::robot::{Direction, NodeMap, NodeSet, Percept, Plan, Wiring};
    use proptest::prelude::*;

    fn percept() -> impl Strategy<Value = Percept> {
        (
            any::<u8>(),
            any::<u8>(),
            any::<u8>(),
            any::<bool>(),
            any::<bool>(),
        )
            .prop_map(|(object, lair, obstacles, emergency, lost)| Percept {
                object: Direction::wrapping(object),
                lair: Direction::wrapping(lair),
                obstacles,
                emergency,
                lost,
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Any percept (fields out of range included), any plan, any
        /// rewards: the controller answers with a valid move and never panics.
        #[test]
        fn any_cycle_yields_a_valid_move(
            cycles in proptest::collection::vec(
                (percept(), 0u8..32, any::<[i16; NODES]>(), any::<bool>()),
                1..120,
            ),
            full in any::<bool>(),
            raw in any::<bool>(),
        ) {
            let inputs = if full { Inputs::Full } else { Inputs::Needed };
            let wiring = if raw { Wiring::Raw } else { Wiring::Engineered };
            let mut robot = RobotHierarchy::<I16F16>::new(robot_params(), 9, inputs, wiring).unwrap();
            for (percept, learning, rewards, end) in cycles {
                let plan = Plan { learning: NodeSet::from_bits(learning).unwrap() };
                let trace = robot.decide(&percept, &plan).unwrap();
                prop_assert!(trace.action.direction.index() < Direction::COUNT);
                prop_assert!(trace.action.speed == 1 || trace.action.speed == 2);
                prop_assert_eq!(trace.learned, plan.learning);
                prop_assert_eq!(Some(trace.action), trace.posted[Node::Final]);
                robot.settle(&NodeMap::new(rewards.map(I16F16::from_num)));
                if end {
                    robot.end_episode();
                }
            }
        }
    }
}

#[test]
fn training_over_the_link_learns_exactly_what_training_in_process_learns() {
    use host_sim::link::remote::Remote;
    use host_sim::link::{InProcess, Link};
    use host_sim::train::robot::Trainee;
    use lcs_nostd::protocol::Device;
    let steps = 4_000;
    let device: Device<I16F16> = Device::new(robot_params(), 0, "test").unwrap();
    let link = Link::new(InProcess::new(device));
    let mut direct =
        RobotHierarchy::<I16F16>::new(robot_params(), 3, Inputs::Needed, Wiring::Raw).unwrap();
    let mut remote =
        Remote::<I16F16, _>::open(link, robot_params(), 3, Inputs::Needed, Wiring::Raw).unwrap();
    let (mut direct_actions, mut remote_actions) = (Vec::new(), Vec::new());
    let config = TrainConfig {
        wiring: Wiring::Raw,
        ..config(TrainMode::Modular, steps, 3)
    };
    train(&mut direct, &config, |seen| {
        direct_actions.push(*seen.trace)
    })
    .unwrap();
    train(&mut remote, &config, |seen| {
        remote_actions.push(*seen.trace)
    })
    .unwrap();
    assert_eq!(direct_actions.len(), steps as usize);
    assert_eq!(direct_actions, remote_actions);
    assert_eq!(remote.frozen().unwrap().rules(), direct.rules());
}
