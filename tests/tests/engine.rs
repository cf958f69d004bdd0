//! Whole-engine properties: determinism, GA invariants, snapshots, saturation.

use host_sim::env::mux::Multiplexer;
use host_sim::env::mux::MuxTask;
use host_sim::train::curve::Better;
use host_sim::train::trials::{mux_params, run, Outcome, RunConfig};
use lcs_nostd::{
    ClassifierSystem, Credit, Decision, Message, Mode, Params, RuleBase, Shape, Strength,
    Xoshiro128, I16F16, I20F12,
};
use proptest::prelude::*;

/// Trains a 6-multiplexer learner for `trials` explore steps and returns it.
fn trained<S: Strength, const N: usize>(seed: u64, trials: u32) -> ClassifierSystem<S, N> {
    trained_on(mux_params(), seed, trials, |_| {})
}

/// [`trained`] on `params`, showing `decided` each step's decision.
fn trained_on<S: Strength, const N: usize>(
    params: Params,
    seed: u64,
    trials: u32,
    mut decided: impl FnMut(&Decision<S>),
) -> ClassifierSystem<S, N> {
    let mux = Multiplexer::new(6).unwrap();
    let mut lcs = ClassifierSystem::<S, N>::new(Shape::new(6, 1).unwrap(), params, seed).unwrap();
    let mut env = Xoshiro128::from_u64(seed.wrapping_add(99));
    for _ in 0..trials {
        let input = mux.random_input(&mut env);
        let decision = lcs.step(&[input], Mode::Explore).unwrap();
        let correct = decision.action.bit(0) == mux.answer(input);
        lcs.reward(S::from_f32(if correct { 100.0 } else { 0.0 }));
        lcs.end_episode();
        decided(&decision);
    }
    lcs
}

fn deterministic<S: Strength>() {
    let a = trained::<S, 128>(7, 3000).snapshot();
    let b = trained::<S, 128>(7, 3000).snapshot();
    let c = trained::<S, 128>(8, 3000).snapshot();
    assert_eq!(a, b, "{}: same seed, different rule base", S::NAME);
    assert_ne!(a, c, "{}: different seeds gave the same rule base", S::NAME);
}

#[test]
fn same_seed_same_rule_base_for_every_numeric_type() {
    deterministic::<I16F16>();
    deterministic::<I20F12>();
    deterministic::<f32>();
    deterministic::<f64>();
}

#[test]
fn ga_keeps_population_size_and_shape() {
    let lcs = trained::<I16F16, 64>(3, 4000);
    assert!(
        lcs.stats().ga_runs > 500,
        "GA ran {} times",
        lcs.stats().ga_runs
    );
    assert_eq!(lcs.classifiers().len(), 64);
    let shape = lcs.shape();
    for rule in lcs.classifiers() {
        let shown = rule.display(shape).to_string();
        // Well-formed: widths, and no value bit outside the cared-for positions.
        assert!(shape.fits(rule), "{shown}");
        assert!(rule.strength >= I16F16::ZERO, "{shown}");
    }
}

#[test]
fn six_multiplexer_learns_in_fixed_and_float() {
    /// 20,000 trials of the 6-multiplexer in strength type `S`, watching for 0.98.
    fn learn<S: Strength>() -> Outcome {
        let config = RunConfig {
            trials: 20_000,
            seed: 1,
            params: mux_params(),
            reward: 100.0,
            window: 1000,
            curve_every: 1000,
            keep_exploits: false,
        };
        let mut task = MuxTask::new(Multiplexer::new(6).unwrap());
        run::<S, 400>(&mut task, &config, &[0.98], Better::Higher, |_| {}).unwrap()
    }
    let fixed = learn::<I16F16>();
    let float = learn::<f32>();
    assert!(fixed.value >= 0.98, "i16f16 accuracy {}", fixed.value);
    assert!(float.value >= 0.98, "f32 accuracy {}", float.value);
    assert!(fixed.reached[0].is_some());
}

#[test]
fn snapshot_round_trips_through_postcard() {
    let lcs = trained::<I16F16, 64>(5, 500);
    let snapshot = lcs.snapshot();
    let bytes = postcard::to_allocvec(&snapshot).unwrap();
    let back: RuleBase<I16F16, 64> = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(back, snapshot);
    let mut fresh = ClassifierSystem::<I16F16, 64>::empty(lcs.shape(), mux_params(), 0).unwrap();
    fresh.restore(&back).unwrap();
    assert_eq!(fresh.classifiers(), lcs.classifiers());
}

#[test]
fn restore_refuses_a_foreign_shape_and_keeps_the_old_rules() {
    let mut lcs = trained::<f32, 64>(5, 200);
    let before = lcs.snapshot();
    let other = trained::<f32, 64>(5, 0);
    let mut foreign = other.snapshot();
    foreign.shape = Shape::new(7, 1).unwrap();
    assert!(lcs.restore(&foreign).is_err());
    assert_eq!(lcs.snapshot(), before);
}

#[test]
fn huge_rewards_saturate_and_are_counted() {
    let params = Params {
        credit: lcs_nostd::Credit::Winner,
        ..Params::default()
    };
    let mut lcs =
        ClassifierSystem::<I16F16, 64>::new(Shape::new(4, 1).unwrap(), params, 1).unwrap();
    let input = Message::from_str_bits("1010").unwrap();
    for _ in 0..50 {
        lcs.step(&[input], Mode::Explore).unwrap();
        lcs.reward(I16F16::MAX);
    }
    assert!(lcs.stats().arith.saturations > 0);
    assert!(lcs.classifiers().iter().any(|c| c.strength == I16F16::MAX));
    // Still a working system.
    assert!(lcs.step(&[input], Mode::Exploit).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Decoding arbitrary bytes as a snapshot never panics, and whatever
    /// decodes is either restored whole or refused whole.
    #[test]
    fn arbitrary_snapshot_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut lcs = trained::<I16F16, 16>(1, 0);
        let before = lcs.snapshot();
        if let Ok(rules) = postcard::from_bytes::<RuleBase<I16F16, 16>>(&bytes) {
            if lcs.restore(&rules).is_err() {
                prop_assert_eq!(lcs.snapshot(), before);
            }
        }
    }

    /// Any message list, any reward, any mode: no panic, and a wrong width is refused.
    #[test]
    fn arbitrary_steps_never_panic(
        steps in proptest::collection::vec((any::<u32>(), 1u8..=32, any::<bool>(), any::<f32>()), 1..200)
    ) {
        let mut lcs =
            ClassifierSystem::<I16F16, 32>::new(Shape::new(8, 2).unwrap(), Params::default(), 2).unwrap();
        for (bits, len, explore, reward) in steps {
            let message = Message::new(bits, len).unwrap();
            let mode = if explore { Mode::Explore } else { Mode::Exploit };
            match lcs.step(&[message], mode) {
                Ok(decision) => prop_assert_eq!(decision.action.len(), 2),
                Err(e) => prop_assert_eq!(e, lcs_nostd::Error::ShapeMismatch),
            }
            lcs.reward(I16F16::from_f32(reward));
        }
        prop_assert_eq!(lcs.classifiers().len(), 32);
    }
}

#[test]
fn woods1_bucket_brigade_finds_food() {
    use host_sim::env::woods::Maze;
    use host_sim::env::woods::WoodsTask;
    use host_sim::train::trials::{maze_params, run};
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../maps/woods1.txt"))
        .unwrap();
    let maze = Maze::parse(&text, "O", "F").unwrap();
    // A mean over seeds: one seed's run can end a bad stretch late (seed 1
    // of the shipped parameters ends at 3.9 steps, the next four near 2.2).
    let steps: Vec<f64> = (1..=5)
        .map(|seed| {
            let config = RunConfig {
                trials: 10_000,
                seed,
                params: maze_params(),
                reward: 1000.0,
                window: 1000,
                curve_every: 1000,
                keep_exploits: false,
            };
            let outcome = run::<I16F16, 400>(
                &mut WoodsTask::new(&maze),
                &config,
                &[3.5],
                Better::Lower,
                |_| {},
            )
            .unwrap();
            assert_eq!(outcome.stats.arith.saturations, 0);
            outcome.value
        })
        .collect();
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    // The optimum is 1.69 steps; ZCS reaches about 3.
    assert!(mean <= 3.0, "mean steps to food {mean}, by seed {steps:?}");
    assert!(steps.iter().all(|&s| s <= 5.0), "a seed lost: {steps:?}");
}

#[test]
fn a_uniform_pick_draws_no_bid_noise() {
    // A uniform pick ignores the bids, so with every learning step picking
    // uniformly any bid noise must leave each decision and each strength
    // as without noise; with bid-proportional picks the noise is drawn and
    // the runs part.
    let run = |credit: Credit, explore_uniform: f32, bid_noise: f32| {
        let params = Params {
            credit,
            explore_uniform,
            bid_noise,
            ..mux_params()
        };
        let mut decisions = Vec::new();
        let lcs = trained_on::<I16F16, 64>(params, 5, 500, |decision| {
            decisions.push((decision.action, decision.winner, decision.bid));
        });
        (decisions, lcs.snapshot())
    };
    for credit in [Credit::Winner, Credit::ActionSet] {
        assert!(run(credit, 1.0, 0.0) == run(credit, 1.0, 5.0), "{credit:?}");
        assert!(run(credit, 0.0, 0.0) != run(credit, 0.0, 5.0), "{credit:?}");
    }
}

/// One exploit step of `lcs` on `list`, against the same step of a new
/// system given the same rules, which bids every rule: the same winner, and
/// with one the same decision (without one each acts at random).
fn exploits_as_a_scan<const N: usize>(lcs: &mut ClassifierSystem<I16F16, N>, list: &[Message]) {
    let mut scanning = ClassifierSystem::<I16F16, N>::empty(lcs.shape(), *lcs.params(), 0).unwrap();
    scanning.restore(&lcs.snapshot()).unwrap();
    let expected = scanning.step(list, Mode::Exploit).unwrap();
    let got = lcs.step(list, Mode::Exploit).unwrap();
    if expected.winner.is_some() {
        assert_eq!(got, expected);
    } else {
        assert_eq!(got.winner, None);
    }
}

/// Random lists for a shape of two 7-bit conditions: up to four messages
/// (the packed matcher's) when `short`, else five to eight (the general one).
fn random_list(rng: &mut Xoshiro128, short: bool) -> Vec<Message> {
    let len = if short {
        1 + rng.below(4)
    } else {
        5 + rng.below(4)
    };
    (0..len)
        .map(|_| Message::new(rng.next_word() & 0x7F, 7).unwrap())
        .collect()
}

/// Runs of `frozen` exploit steps between runs of learning steps paid at
/// random, each exploit step held to a scan ([`exploits_as_a_scan`]).
fn frozen_runs_decide_as_scans<const N: usize>(
    mut lcs: ClassifierSystem<I16F16, N>,
    seed: u64,
    mut list: impl FnMut(&mut Xoshiro128) -> Vec<Message>,
) {
    let mut rng = Xoshiro128::from_u64(seed);
    for _ in 0..3 {
        for _ in 0..N + 100 {
            exploits_as_a_scan(&mut lcs, &list(&mut rng));
        }
        for _ in 0..300 {
            lcs.step(&list(&mut rng), Mode::Explore).unwrap();
            lcs.reward(I16F16::from_f32(rng.below(100) as f32));
            lcs.end_episode();
        }
    }
}

#[test]
fn a_frozen_system_decides_by_its_bid_order_as_by_a_scan() {
    let params = Params {
        credit: Credit::Winner,
        ..mux_params()
    };
    let mux = Multiplexer::new(6).unwrap();
    let mux_list = |rng: &mut Xoshiro128| vec![mux.random_input(rng)];
    let single = Shape::new(6, 1).unwrap();
    // Fresh: every strength equal, so bids tie within each specificity.
    frozen_runs_decide_as_scans(
        ClassifierSystem::<I16F16, 32>::new(single, params, 3).unwrap(),
        1,
        mux_list,
    );
    frozen_runs_decide_as_scans(
        ClassifierSystem::<I16F16, 400>::new(single, params, 3).unwrap(),
        2,
        mux_list,
    );
    frozen_runs_decide_as_scans(
        trained_on::<I16F16, 32>(params, 4, 3000, |_| {}),
        3,
        mux_list,
    );
    frozen_runs_decide_as_scans(
        trained_on::<I16F16, 400>(params, 5, 3000, |_| {}),
        4,
        mux_list,
    );
    let double = Shape::with_conditions(2, 7, 4).unwrap();
    for short in [true, false] {
        let system = ClassifierSystem::<I16F16, 32>::new(double, params, 6).unwrap();
        frozen_runs_decide_as_scans(system, 7, |rng| random_list(rng, short));
    }
}

#[test]
fn a_bid_order_is_dropped_when_the_rules_change() {
    let params = Params {
        credit: Credit::Winner,
        ga_period: 1000,
        ..mux_params()
    };
    let shape = Shape::with_conditions(2, 7, 4).unwrap();
    let mut rng = Xoshiro128::from_u64(11);
    let mut lcs = ClassifierSystem::<I16F16, 32>::new(shape, params, 1).unwrap();
    let other = ClassifierSystem::<I16F16, 32>::new(shape, params, 2)
        .unwrap()
        .snapshot();
    let frozen_run = |lcs: &mut ClassifierSystem<I16F16, 32>, rng: &mut Xoshiro128| {
        for _ in 0..40 {
            exploits_as_a_scan(lcs, &random_list(rng, true));
        }
    };
    frozen_run(&mut lcs, &mut rng);
    lcs.restore(&other).unwrap();
    frozen_run(&mut lcs, &mut rng);
    lcs.reset(shape, params, 3).unwrap();
    frozen_run(&mut lcs, &mut rng);
    // A learning cycle left to settle, then frozen steps (which must not
    // sort over its match set), then its settlement: as with one frozen
    // step (which, as any, drops the cycle's winners) and no GA between.
    let list = random_list(&mut rng, true);
    let mut one_step = lcs.clone();
    for system in [&mut lcs, &mut one_step] {
        system.cycle(&list, Mode::Explore).unwrap();
    }
    one_step
        .step(&random_list(&mut rng, true), Mode::Exploit)
        .unwrap();
    for _ in 0..40 {
        lcs.step(&random_list(&mut rng, true), Mode::Exploit)
            .unwrap();
    }
    for system in [&mut lcs, &mut one_step] {
        system.settle(&[I16F16::from_f32(50.0)], 0, |_, _, _| {});
    }
    assert_eq!(lcs.snapshot(), one_step.snapshot());
    frozen_run(&mut lcs, &mut rng);
}

#[test]
fn a_learning_step_on_an_empty_list_breaks_the_bucket_brigade_chain() {
    // Nothing can match an empty list, so the step has no winners: the next
    // step's bid must then be paid to no one, as after the end of an episode.
    let shape = Shape::new(4, 1).unwrap();
    let input = Message::from_str_bits("1010").unwrap();
    let mut chained: ClassifierSystem<f32, 16> =
        ClassifierSystem::new(shape, Params::default(), 5).unwrap();
    let mut ended = chained.clone();
    for lcs in [&mut chained, &mut ended] {
        lcs.step(&[input], Mode::Explore).unwrap();
        let empty = lcs.step(&[], Mode::Explore).unwrap();
        assert_eq!(empty.winner, None);
    }
    ended.end_episode();
    let before = chained.snapshot();
    for lcs in [&mut chained, &mut ended] {
        lcs.step(&[input], Mode::Explore).unwrap();
    }
    assert_ne!(chained.snapshot(), before, "the third step settled nothing");
    assert_eq!(chained.snapshot(), ended.snapshot());
}
