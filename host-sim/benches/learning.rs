//! Host speed: one learning step of a 64-classifier system, and multiplexer
//! trials per second with the shipped defaults, of the strength-based
//! learner and of XCS (`--learner xcs`; XCSF 1.5 runs 9,000-22,000 trials a
//! second on this machine, docs/peers.md).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use host_sim::env::mux::Multiplexer;
use host_sim::env::mux::MuxTask;
use host_sim::train::curve::Better;
use host_sim::train::trials::{mux_params, run, run_xcs, xcs_mux_params, RunConfig};
use lcs_nostd::{ClassifierSystem, Message, Mode, Shape, Strength, Xoshiro128, I16F16};
use std::hint::black_box;

fn learning_step<S: Strength>(c: &mut Criterion) {
    // The robot's shape: a 16-bit percept, a 4-bit action.
    let shape = Shape::new(16, 4).unwrap();
    let mut lcs = ClassifierSystem::<S, 64>::new(shape, mux_params(), 1).unwrap();
    let mut env = Xoshiro128::from_u64(2);
    let reward = S::from_f32(100.0);
    c.bench_function(
        &format!("learning step, 64 classifiers, {}", S::NAME),
        |b| {
            b.iter(|| {
                let input = Message::new(env.next_word(), 16).unwrap();
                let decision = lcs.step(black_box(&[input]), Mode::Explore).unwrap();
                if decision.action.bit(0) == input.bit(0) {
                    lcs.reward(reward);
                }
            })
        },
    );
}

fn hierarchy_cycle(c: &mut Criterion) {
    use host_sim::train::robot::{robot_params, RobotHierarchy};
    use lcs_nostd::robot::{Controller, Direction, Inputs, Node, Percept, Plan, Wiring};
    let mut env = Xoshiro128::from_u64(3);
    let mut percept = move || Percept {
        object: Direction::wrapping(env.below(8) as u8),
        lair: Direction::wrapping(env.below(8) as u8),
        obstacles: (env.next_word() & env.next_word() & 0xFF) as u8,
        emergency: env.below(4) == 0,
        lost: env.below(8) == 0,
    };
    let reward = I16F16::from_f32(100.0);
    let mut group = c.benchmark_group("hierarchy cycle, 5 x 32 classifiers, i16f16");
    for (name, plan) in [
        (
            "learning (level 1)",
            Plan::learning(&[Node::Chase, Node::Escape, Node::Avoid]),
        ),
        ("learning (all five)", Plan::learning(&Node::ALL)),
        ("exploit", Plan::FROZEN),
    ] {
        let mut robot =
            RobotHierarchy::<I16F16>::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| {
                let trace = robot.decide(black_box(&percept()), &plan).unwrap();
                let rewards = trace
                    .learned
                    .flags()
                    .map(|l| if l { reward } else { I16F16::ZERO });
                robot.settle(&rewards);
            })
        });
    }
    group.finish();
}

fn mux_trials(c: &mut Criterion) {
    let trials = 10_000;
    let config = RunConfig {
        trials,
        seed: 1,
        params: mux_params(),
        reward: 100.0,
        window: 1000,
        curve_every: trials,
        keep_exploits: false,
    };
    let mut group = c.benchmark_group("6-multiplexer");
    group.throughput(Throughput::Elements(trials as u64));
    group.sample_size(20);
    group.bench_function("10k trials, 400 classifiers, i16f16", |b| {
        b.iter(|| {
            run::<I16F16, 400>(
                &mut MuxTask::new(Multiplexer::new(6).unwrap()),
                &config,
                &[],
                Better::Higher,
                |_| {},
            )
            .unwrap()
        })
    });
    let xcs = RunConfig {
        reward: 1000.0,
        ..config
    };
    group.bench_function("10k trials, xcs, 400 micro-classifiers, i16f16", |b| {
        b.iter(|| {
            run_xcs::<I16F16, 400>(
                &mut MuxTask::new(Multiplexer::new(6).unwrap()),
                &xcs,
                xcs_mux_params(xcs.reward, 400),
                &[],
                Better::Higher,
                |_| {},
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    learning_step::<I16F16>,
    learning_step::<f32>,
    hierarchy_cycle,
    mux_trials
);
criterion_main!(benches);
