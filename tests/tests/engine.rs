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

/// Exploit steps of `lcs`, frozen for long runs between learning runs,
/// against the same steps of a copy that bids every rule: `restore` puts
/// the same rules back and forgets the bid order.
fn exploits_as_a_scan<const N: usize>(mut lcs: ClassifierSystem<I16F16, N>, seed: u64) {
    let mux = Multiplexer::new(6).unwrap();
    let mut env = Xoshiro128::from_u64(seed);
    for run in 0..3 {
        for step in 0..N as u32 + 200 {
            let input = mux.random_input(&mut env);
            let mut scanning = lcs.clone();
            scanning.restore(&lcs.snapshot()).unwrap();
            let expected = scanning.step(&[input], Mode::Exploit).unwrap();
            let got = lcs.step(&[input], Mode::Exploit).unwrap();
            assert_eq!(got, expected, "N = {N}, run {run}, exploit step {step}");
        }
        for _ in 0..300 {
            let input = mux.random_input(&mut env);
            let decision = lcs.step(&[input], Mode::Explore).unwrap();
            let correct = decision.action.bit(0) == mux.answer(input);
            lcs.reward(I16F16::from_f32(if correct { 100.0 } else { 0.0 }));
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
    let shape = Shape::new(6, 1).unwrap();
    // Fresh: every strength equal, so bids tie within each specificity.
    exploits_as_a_scan(
        ClassifierSystem::<I16F16, 32>::new(shape, params, 3).unwrap(),
        1,
    );
    exploits_as_a_scan(
        ClassifierSystem::<I16F16, 400>::new(shape, params, 3).unwrap(),
        2,
    );
    exploits_as_a_scan(trained_on::<I16F16, 32>(params, 4, 3000, |_| {}), 3);
    exploits_as_a_scan(trained_on::<I16F16, 400>(params, 5, 3000, |_| {}), 4);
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
