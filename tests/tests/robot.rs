//! The robot end to end: training reaches the paper's behaviour, runs are
//! reproducible, and saved rules behave like the live ones.

use host_sim::train::{
    evaluate, evaluation_seed, robot_params, train, RobotHierarchy, RobotMonolithic, TrainConfig,
    TrainMode,
};
use host_sim::world::{Map, WorldConfig};
use lcs_nostd::robot::Controller;
use lcs_nostd::{Strength, I16F16};

fn config(mode: TrainMode, steps: u64, seed: u64) -> TrainConfig {
    TrainConfig {
        mode,
        steps,
        seed,
        map: Map::paper(),
        world: WorldConfig::default(),
        reward: 100.0,
        penalty: 100.0,
        window: 1000,
        eval_steps: 5000,
        curve_every: 1000,
    }
}

fn modular<S: Strength>(seed: u64, steps: u64) -> (RobotHierarchy<S>, f64) {
    let mut robot = RobotHierarchy::<S>::new(robot_params(), seed).unwrap();
    let reports = train(&mut robot, &config(TrainMode::Modular, steps, seed), |_| {}).unwrap();
    (robot, reports.last().unwrap().exploit_ratio)
}

#[test]
fn modular_shaping_learns_the_complex_behaviour() {
    let (_, fixed) = modular::<I16F16>(1, 30_000);
    let (_, float) = modular::<f32>(1, 30_000);
    // The full run (300,000 steps) reaches 0.99; this short one must clearly work.
    assert!(fixed >= 0.95, "i16f16 exploit ratio {fixed}");
    assert!(float >= 0.95, "f32 exploit ratio {float}");
}

#[test]
fn each_phase_trains_only_its_level() {
    let mut robot = RobotHierarchy::<I16F16>::new(robot_params(), 2).unwrap();
    let before = robot.rules();
    let reports = train(&mut robot, &config(TrainMode::Modular, 4_000, 2), |_| {}).unwrap();
    let after = robot.rules();
    assert_eq!(
        reports.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        ["level 1", "level 2", "level 3"]
    );
    assert_eq!(reports.iter().map(|r| r.steps).sum::<u64>(), 4_000);
    for (name, changed) in [
        ("CHASE", after.chase != before.chase),
        ("ESCAPE", after.escape != before.escape),
        ("AVOID", after.avoid != before.avoid),
        ("SELECT", after.select != before.select),
        ("FINAL", after.final_ != before.final_),
    ] {
        assert!(changed, "{name} never learned");
    }
}

#[test]
fn same_seed_same_rules_and_moves() {
    let (a, ra) = modular::<I16F16>(3, 6_000);
    let (b, rb) = modular::<I16F16>(3, 6_000);
    let (c, _) = modular::<I16F16>(4, 6_000);
    assert_eq!(a.rules(), b.rules());
    assert_eq!(ra, rb);
    assert_ne!(a.rules(), c.rules());
    let (f, _) = modular::<f32>(3, 6_000);
    let (g, _) = modular::<f32>(3, 6_000);
    assert_eq!(f.rules(), g.rules());
}

#[test]
fn frozen_evaluation_changes_nothing() {
    let (mut robot, _) = modular::<f32>(5, 6_000);
    let mut twin = robot.clone();
    let before = robot.rules();
    let (map, world) = (Map::paper(), WorldConfig::default());
    let first = evaluate(
        &mut robot,
        &map,
        &world,
        evaluation_seed(5),
        3_000,
        |_, _| {},
    )
    .unwrap();
    let second = evaluate(
        &mut twin,
        &map,
        &world,
        evaluation_seed(5),
        3_000,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(robot.rules(), before);
    // The same controller state gives the same evaluation, move for move.
    assert_eq!(first, second);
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
    assert_eq!(
        stats[lcs_nostd::robot::Node::Final as usize].learning_steps,
        20_000
    );
    // While learning it is right far above chance (about 1 move in 16);
    // frozen, it often loops on an unseen state (see the README's table).
    assert!(reports[0].window_ratio > 0.5, "{}", reports[0].window_ratio);
}

mod no_panic {
    use super::*;
    use lcs_nostd::robot::{Move, Node, Percept, Plan, NODES};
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
                object,
                lair,
                obstacles,
                emergency,
                lost,
            })
    }

    fn plan() -> impl Strategy<Value = Plan> {
        (
            any::<[bool; NODES]>(),
            proptest::option::of((any::<u8>(), any::<u8>())),
        )
            .prop_map(|(learning, intent)| Plan {
                learning,
                intent: intent.map(|(direction, speed)| Move { direction, speed }),
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Any percept (fields out of range included), any plan, any credit:
        /// the controller answers with a valid move and never panics.
        #[test]
        fn any_cycle_yields_a_valid_move(
            cycles in proptest::collection::vec((percept(), plan(), any::<[bool; NODES]>()), 1..120)
        ) {
            let mut robot = RobotHierarchy::<I16F16>::new(robot_params(), 9).unwrap();
            for (percept, plan, credit) in cycles {
                let trace = robot.decide(&percept, &plan).unwrap();
                prop_assert!(trace.action.direction < 8);
                prop_assert!(trace.action.speed == 1 || trace.action.speed == 2 || plan.intent.is_some());
                for node in Node::ALL {
                    prop_assert!(!trace.learned[node as usize] || plan.learning[node as usize]);
                }
                robot.reinforce(&credit, I16F16::from_num(100));
                robot.end_episode();
            }
        }
    }
}

#[test]
fn training_over_the_link_learns_exactly_what_training_in_process_learns() {
    use host_sim::link::{InProcess, Link};
    use host_sim::remote::Remote;
    use host_sim::train::Trainee;
    use lcs_nostd::protocol::Device;
    let (mut direct, steps) = (
        RobotHierarchy::<I16F16>::new(robot_params(), 3).unwrap(),
        3_000,
    );
    let device: Device<I16F16, 64> = Device::new(robot_params(), 0, "test").unwrap();
    let mut remote =
        Remote::<I16F16, _>::open(Link::new(InProcess::new(device)), robot_params(), 3).unwrap();
    let (mut direct_actions, mut remote_actions) = (Vec::new(), Vec::new());
    let config = config(TrainMode::Modular, steps, 3);
    train(&mut direct, &config, |seen| {
        direct_actions.push(seen.trace.action)
    })
    .unwrap();
    train(&mut remote, &config, |seen| {
        remote_actions.push(seen.trace.action)
    })
    .unwrap();
    assert_eq!(direct_actions.len(), steps as usize);
    assert_eq!(direct_actions, remote_actions);
    assert_eq!(remote.frozen().unwrap().rules(), direct.rules());
}
