//! Unit tests of the XCS updates, and the 6-multiplexer.

use super::mutation::{self, MutationRates};
use super::*;
use crate::condition::Ternary;
use fixed::types::I16F16;
use std::vec::Vec;

/// The defaults as an f64 learner holds them (from f32).
const BETA: f64 = 0.2f32 as f64;
const ALPHA: f64 = 0.1f32 as f64;

fn message(bits: u32, width: u8) -> Message {
    Message::new(bits, width).unwrap()
}

/// A classifier of the given condition (text, position 0 first) and action.
fn rule<S: Strength>(condition: &str, action: u8) -> XcsClassifier<S> {
    let c: crate::Condition = condition.parse().unwrap();
    XcsClassifier::new(
        c.ternary(),
        action,
        S::from_f32(10.0),
        S::ZERO,
        S::from_f32(0.01),
        0,
    )
}

#[test]
fn covering_fills_the_match_set_with_theta_mna_actions() {
    let mut xcs: Xcs<f32, 64> = Xcs::new(XcsParams::default(), 6, 4, 1).unwrap();
    let decision = xcs.decide(message(0b101101, 6), true).unwrap();
    assert!(decision.action < 4);
    assert_eq!(xcs.stats().covers, 4);
    for action in 0..4 {
        assert!(xcs.prediction_of(action).is_some());
    }
    assert!(xcs.classifiers().iter().all(|c| c.matches(0b101101)));
    xcs.reward(0.0, true).unwrap();
    // Matching classifiers are not covered again.
    xcs.decide(message(0b101101, 6), false).unwrap();
    assert_eq!(xcs.stats().covers, 4);

    let params = XcsParams {
        theta_mna: 1,
        ..XcsParams::default()
    };
    let mut one: Xcs<f32, 64> = Xcs::new(params, 6, 4, 1).unwrap();
    one.decide(message(0b000111, 6), true).unwrap();
    assert_eq!(one.stats().covers, 1);
    assert_eq!(
        Xcs::<f32, 64>::new(
            XcsParams {
                theta_mna: 5,
                ..params
            },
            6,
            4,
            1
        )
        .unwrap_err(),
        XcsError::Param(XcsParamError::Range(XcsParam::ThetaMna))
    );
}

#[test]
fn new_refuses_bad_shapes() {
    let p = XcsParams::default();
    assert_eq!(Xcs::<f32, 8>::new(p, 0, 2, 1).unwrap_err(), XcsError::Width);
    assert_eq!(
        Xcs::<f32, 8>::new(p, 33, 2, 1).unwrap_err(),
        XcsError::Width
    );
    assert_eq!(
        Xcs::<f32, 8>::new(p, 6, 0, 1).unwrap_err(),
        XcsError::Actions
    );
    assert_eq!(
        Xcs::<f32, 0>::new(p, 6, 2, 1).unwrap_err(),
        XcsError::Capacity
    );
    let mut xcs: Xcs<f32, 8> = Xcs::new(p, 6, 2, 1).unwrap();
    assert_eq!(xcs.reward(0.0, true), Err(XcsError::NoDecision));
    assert_eq!(
        xcs.decide(message(1, 5), true),
        Err(XcsError::ShapeMismatch)
    );
    xcs.decide(message(1, 6), true).unwrap();
    assert_eq!(xcs.decide(message(1, 6), true), Err(XcsError::RewardDue));
}

/// A learner holding exactly `rules`, all in the action set.
fn holding<S: Strength, const N: usize>(
    params: XcsParams,
    rules: &[XcsClassifier<S>],
) -> Xcs<S, N> {
    let mut xcs: Xcs<S, N> = Xcs::new(params, 3, 2, 1).unwrap();
    for (i, &r) in rules.iter().enumerate() {
        xcs.micro += r.numerosity as u32;
        xcs.population.push(r).unwrap();
        xcs.sets[ACTION].push(i as u16).unwrap();
    }
    xcs
}

#[test]
fn the_mam_averages_the_first_updates_then_steps_by_beta() {
    let params = XcsParams {
        as_subsumption: false,
        ..XcsParams::default()
    };
    let mut xcs = holding::<f64, 4>(params, &[rule("1#0", 0)]);
    let payoffs = [100.0, 200.0, 600.0, 300.0, 1000.0, 0.0];
    let mut sum = 0.0;
    for (k, &p) in payoffs.iter().enumerate() {
        let before = xcs.population[0];
        xcs.update_set(ACTION, p);
        let c = xcs.population[0];
        assert_eq!(c.experience, k as u32 + 1);
        if k < 4 {
            // exp < 1 / beta = 5: the running mean of the payoffs.
            sum += p;
            assert!(
                (c.prediction - sum / (k + 1) as f64).abs() < 1e-9,
                "{k}: {}",
                c.prediction
            );
            let miss = (p - c.prediction).abs();
            let error = before.error + (miss - before.error) / (k + 1) as f64;
            assert!((c.error - error).abs() < 1e-9);
        } else {
            let prediction = before.prediction + BETA * (p - before.prediction);
            assert!((c.prediction - prediction).abs() < 1e-9);
            let error = before.error + BETA * ((p - c.prediction).abs() - before.error);
            assert!((c.error - error).abs() < 1e-9);
        }
        // A lone classifier: its action-set size is its numerosity, 1.
        assert!((c.action_set_size - 1.0).abs() < 1e-9);
    }
    // Hand-worked: 100, 150, 300, 300, then 300 + 0.2 * 700 = 440, 352
    // (beta is the f32 0.2, 3e-9 above it).
    assert!((xcs.population[0].prediction - 352.0).abs() < 1e-5);
}

#[test]
fn accuracy_is_one_below_eps0_and_alpha_times_the_power_above() {
    let mut xcs: Xcs<f64, 4> = Xcs::new(XcsParams::default(), 3, 2, 1).unwrap();
    assert_eq!(xcs.accuracy(9.99), 1.0);
    assert!((xcs.accuracy(20.0) - ALPHA * 0.5f64.powi(5)).abs() < 1e-15);
    assert!((xcs.accuracy(10.0) - ALPHA).abs() < 1e-15);

    let mut fixed: Xcs<I16F16, 4> = Xcs::new(XcsParams::default(), 3, 2, 1).unwrap();
    assert_eq!(fixed.accuracy(I16F16::from_num(5)), I16F16::ONE);
    let kappa = fixed.accuracy(I16F16::from_num(20)).to_num::<f64>();
    assert!((kappa - 0.003125).abs() < 2e-5, "{kappa}");
    // The largest error: the power shrinks toward zero, nothing overflows.
    assert_eq!(fixed.accuracy(I16F16::MAX), I16F16::ZERO);
    assert_eq!(fixed.stats().arith, Arith::default());
}

#[test]
fn fitness_moves_toward_the_relative_accuracy() {
    let params = XcsParams {
        as_subsumption: false,
        ..XcsParams::default()
    };
    // Both predict 100 and get it: errors stay 0, both accurate; the one of
    // numerosity 3 takes 3/4 of the relative accuracy.
    let mut a = rule::<f64>("1##", 0);
    a.prediction = 100.0;
    a.numerosity = 3;
    let mut b = rule::<f64>("1#0", 0);
    b.prediction = 100.0;
    let mut xcs = holding::<f64, 4>(params, &[a, b]);
    xcs.update_set(ACTION, 100.0);
    let (fa, fb) = (xcs.population[0].fitness, xcs.population[1].fitness);
    let f_i = 0.01f32 as f64;
    assert!((fa - (f_i + BETA * (0.75 - f_i))).abs() < 1e-12, "{fa}");
    assert!((fb - (f_i + BETA * (0.25 - f_i))).abs() < 1e-12, "{fb}");
    // The action-set size is the set's numerosity, 4, after one update.
    assert!((xcs.population[1].action_set_size - 4.0).abs() < 1e-12);
}

#[test]
fn error_first_measures_the_miss_against_the_prediction_before_its_update() {
    let updated = |error_first: bool| {
        let params = XcsParams {
            as_subsumption: false,
            error_first,
            ..XcsParams::default()
        };
        // Prediction 10, error 0; paid 1000 then 0 (the MAM averages both).
        let mut xcs = holding::<f64, 4>(params, &[rule("1#0", 0)]);
        xcs.update_set(ACTION, 1000.0);
        let first = xcs.population[0];
        xcs.update_set(ACTION, 0.0);
        let second = xcs.population[0];
        (
            first.prediction,
            first.error,
            second.prediction,
            second.error,
        )
    };
    // After: p 1000, eps |1000 - 1000| = 0; then p 500, eps (0 + 500) / 2.
    assert_eq!(updated(false), (1000.0, 0.0, 500.0, 250.0));
    // Before: eps |1000 - 10| = 990, p 1000; then eps (990 + 1000) / 2, p 500.
    assert_eq!(updated(true), (1000.0, 990.0, 500.0, 995.0));
}

#[test]
fn a_set_of_inaccurate_classifiers_keeps_its_relative_accuracies_in_fixed_point() {
    let params = XcsParams {
        as_subsumption: false,
        ..XcsParams::default()
    };
    // Errors 200 and 400 (eps0 10), which payoffs equal to the predictions
    // shrink by the same factor 1 - beta: kappa = 0.1 (10 / eps)^5 is about
    // 1e-8 and 3e-10, zero in I16F16; their ratio is 2^5, so the relative
    // accuracies are 32/33 and 1/33.
    let relative = |xcs: &Xcs<I16F16, 4>, i: usize| {
        let f_i = 0.01f32 as f64;
        (xcs.population[i].fitness.to_num::<f64>() - f_i * (1.0 - BETA)) / BETA
    };
    let mut rules = [rule::<I16F16>("1##", 0), rule::<I16F16>("1#0", 0)];
    for (r, error) in rules.iter_mut().zip([200, 400]) {
        r.prediction = I16F16::from_num(100);
        r.error = I16F16::from_num(error);
        r.experience = 100;
    }
    let mut xcs = holding::<I16F16, 4>(params, &rules);
    xcs.update_set(ACTION, I16F16::from_num(100));
    assert_eq!(xcs.accuracy(xcs.population[0].error), I16F16::ZERO);
    assert!(
        (relative(&xcs, 0) - 32.0 / 33.0).abs() < 1e-3,
        "{}",
        relative(&xcs, 0)
    );
    assert!(
        (relative(&xcs, 1) - 1.0 / 33.0).abs() < 1e-3,
        "{}",
        relative(&xcs, 1)
    );
}

#[test]
fn self_adaptive_mutation_draws_inherits_and_adapts_each_classifier_s_rates() {
    let params = XcsParams {
        mutation: XcsMutation::SelfAdaptive,
        ..XcsParams::default()
    };
    let mut xcs: Xcs<f64, 64> = Xcs::new(params, 6, 2, 3).unwrap();
    for bits in 0..8 {
        xcs.decide(message(bits, 6), false).unwrap();
        xcs.reward(0.0, true).unwrap();
    }
    let drawn: Vec<MutationRates> = xcs.classifiers().iter().map(|c| c.mutation).collect();
    // Each cover draws its two levels: mostly high, and not all alike.
    assert_eq!(drawn.len() as u32, xcs.stats().covers);
    let high = drawn
        .iter()
        .filter(|m| mutation::rate(m.condition()) > 0.1)
        .count();
    assert!(drawn.len() >= 6 && 2 * high > drawn.len(), "{drawn:?}");
    assert!(drawn.iter().any(|m| m.condition() != m.action()));
    // A parent of the highest levels (rate 1, or nearly, after the step):
    // its children inherit high rates and mutate at almost every position.
    let mut parent = rule::<f64>("1#0", 0);
    parent.mutation = MutationRates::new(mutation::LEVELS - 1, mutation::LEVELS - 1);
    let no_crossover = XcsParams {
        chi: 0.0,
        theta_ga: 0,
        ..params
    };
    let mut xcs = holding::<f64, 8>(no_crossover, &[parent]);
    xcs.stats.explore_steps = 1;
    xcs.run_ga(ACTION, 0b001);
    let children = &xcs.classifiers()[1..];
    assert!(!children.is_empty());
    for child in children {
        let levels = (child.mutation.condition(), child.mutation.action());
        assert!(levels.0 >= 9 && levels.1 >= 9, "{levels:?}");
        assert_ne!(child.condition, parent.condition);
    }
    // Fixed mutation leaves the rates unused.
    let mut fixed: Xcs<f64, 64> = Xcs::new(XcsParams::default(), 6, 2, 3).unwrap();
    fixed.decide(message(5, 6), true).unwrap();
    assert!(fixed
        .classifiers()
        .iter()
        .all(|c| c.mutation == MutationRates::UNUSED));
}

#[test]
fn insertion_merges_identical_classifiers() {
    let mut xcs: Xcs<f32, 4> = Xcs::new(XcsParams::default(), 3, 2, 1).unwrap();
    xcs.insert(rule("1#0", 1));
    xcs.insert(rule("1#0", 1));
    xcs.insert(rule("1#0", 0));
    assert_eq!(xcs.classifiers().len(), 2);
    assert_eq!(xcs.classifiers()[0].numerosity, 2);
    assert_eq!(xcs.micro_population(), 3);
}

#[test]
fn action_set_subsumption_absorbs_the_specific_rules() {
    let mut general = rule::<f32>("1##", 0);
    general.experience = 30;
    general.prediction = 1000.0;
    general.numerosity = 2;
    let mut specific = rule::<f32>("1#0", 0);
    specific.numerosity = 3;
    specific.prediction = 1000.0;
    let other = rule::<f32>("0#0", 0);
    let mut xcs = holding::<f32, 8>(XcsParams::default(), &[specific, general, other]);
    assert!(xcs.does_subsume(&general, &specific));
    assert!(!xcs.does_subsume(&specific, &general));
    assert!(!xcs.does_subsume(&general, &other));
    xcs.update_set(ACTION, 1000.0);
    assert_eq!(xcs.classifiers().len(), 2);
    let merged = xcs
        .classifiers()
        .iter()
        .find(|c| c.condition.care == 0b001)
        .unwrap();
    assert_eq!(merged.numerosity, 5);
    assert_eq!(xcs.micro_population(), 6);
    assert_eq!(xcs.stats().subsumptions, 3);
    // The sets follow the moves: both remaining rules are still in [A].
    let mut set: Vec<u16> = xcs.sets[ACTION].iter().copied().collect();
    set.sort();
    assert_eq!(set, [0, 1]);
    // An inexperienced or inaccurate rule does not subsume.
    let mut young = general;
    young.experience = 20;
    assert!(!xcs.does_subsume(&young, &specific));
    let mut wrong = general;
    wrong.error = 10.0;
    assert!(!xcs.does_subsume(&wrong, &specific));
}

#[test]
fn ga_subsumption_absorbs_an_offspring_of_an_accurate_general_parent() {
    let mut parent = rule::<f32>("###", 1);
    parent.experience = 100;
    parent.fitness = 1.0;
    let params = XcsParams {
        mu: 0.0,
        theta_ga: 0,
        ..XcsParams::default()
    };
    let mut xcs = holding::<f32, 8>(params, &[parent]);
    xcs.stats.explore_steps = 10;
    // The offspring of the fully general rule: copies, subsumed? Not
    // strictly more general than a copy: merged by insertion instead.
    xcs.run_ga(ACTION, 0b101);
    assert_eq!(xcs.classifiers().len(), 1);
    assert_eq!(xcs.classifiers()[0].numerosity, 3);
    assert_eq!(xcs.stats().ga_runs, 1);
    assert!(xcs.classifiers()[0].time_stamp == 10);
    // A specific offspring of it is absorbed by GA subsumption.
    xcs.pinned = [0, NONE];
    let child = rule::<f32>("1#1", 1);
    xcs.insert_offspring(child);
    assert_eq!(xcs.classifiers().len(), 1);
    assert_eq!(xcs.classifiers()[0].numerosity, 4);
    assert_eq!(xcs.stats().subsumptions, 1);
}

#[test]
fn an_offspring_starts_from_a_tenth_of_its_parents_fitness_per_micro_classifier() {
    let mut parent = rule::<f64>("1#0", 0);
    parent.numerosity = 4;
    parent.fitness = 0.8;
    parent.prediction = 700.0;
    parent.experience = 100;
    // No crossover; every position and the action mutate, so the children
    // (both "#0#" -> 1, niche-mutated toward the input 1?0) are new rules.
    let params = XcsParams {
        chi: 0.0,
        mu: 1.0,
        theta_ga: 0,
        ..XcsParams::default()
    };
    let mut xcs = holding::<f64, 8>(params, &[parent]);
    xcs.stats.explore_steps = 1;
    xcs.run_ga(ACTION, 0b001);
    assert_eq!(xcs.classifiers().len(), 2);
    let child = xcs.classifiers()[1];
    assert_eq!(
        child.condition,
        Ternary {
            care: 0b010,
            value: 0
        }
    );
    assert_eq!(
        (child.action, child.numerosity, child.experience),
        (1, 2, 0)
    );
    assert_eq!(child.prediction, 700.0);
    let reduction = 0.1f32 as f64;
    assert!(
        (child.fitness - 0.8 / 4.0 * reduction).abs() < 1e-12,
        "{}",
        child.fitness
    );
    assert_eq!(xcs.micro_population(), 6);
}

#[test]
fn deletion_keeps_the_micro_population_within_its_bound() {
    let params = XcsParams {
        max_population: 30,
        ..XcsParams::default()
    };
    // Fewer slots than micro-classifiers: slots run out too.
    let mut xcs: Xcs<I16F16, 20> = Xcs::new(params, 6, 2, 3).unwrap();
    let mut inputs = Xoshiro128::from_u64(9);
    for step in 0..3000 {
        let bits = inputs.next_word() & 63;
        let decision = xcs.decide(message(bits, 6), step % 2 == 0).unwrap();
        let reward = if decision.action as u32 == multiplexer(bits) {
            1000.0
        } else {
            0.0
        };
        xcs.reward(I16F16::from_num(reward), true).unwrap();
        let sum: u32 = xcs.classifiers().iter().map(|c| c.numerosity as u32).sum();
        assert_eq!(sum, xcs.micro_population());
        assert!(sum <= 30);
        assert!(xcs.classifiers().iter().all(|c| c.numerosity >= 1));
    }
    assert!(xcs.stats().deletions > 0);
}

#[test]
fn deletion_prefers_large_niches_and_unfit_experienced_rules() {
    let mut xcs: Xcs<f64, 4> = Xcs::new(XcsParams::default(), 3, 2, 1).unwrap();
    let mut fit = rule::<f64>("1##", 0);
    fit.fitness = 0.9;
    fit.experience = 50;
    fit.action_set_size = 2.0;
    let mut unfit = fit;
    unfit.condition = Ternary {
        care: 0b011,
        value: 0b001,
    };
    unfit.fitness = 0.001;
    let mean = (0.9 + 0.001) / 2.0;
    let below = xcs.unfit_below(mean);
    assert_eq!(xcs.vote(&fit, mean, below), 2.0);
    assert!((xcs.vote(&unfit, mean, below) - 2.0 * mean / 0.001).abs() < 1e-9);
    let mut young = unfit;
    young.experience = 20;
    assert_eq!(xcs.vote(&young, mean, below), 2.0);
    xcs.insert(fit);
    xcs.insert(unfit);
    xcs.delete_one();
    assert_eq!(xcs.classifiers().len(), 1);
    assert_eq!(
        xcs.classifiers()[0].fitness,
        0.9,
        "the unfit one goes (vote 900 to 2)"
    );
}

#[test]
fn multi_step_reward_travels_back_discounted() {
    // A chain of two steps: input 0 then input 1; only the second step's
    // action pays 1000. The first step's action set learns 0.71 * PA.
    let params = XcsParams {
        p_hash: 0.0,
        theta_ga: 1_000_000,
        exploit_updates: true,
        ..XcsParams::default()
    };
    let mut xcs: Xcs<f64, 16> = Xcs::new(params, 2, 1, 1).unwrap();
    for _ in 0..60 {
        xcs.decide(message(0b00, 2), true).unwrap();
        xcs.reward(0.0, false).unwrap();
        xcs.decide(message(0b11, 2), true).unwrap();
        xcs.reward(1000.0, true).unwrap();
    }
    let first = xcs.classifiers().iter().find(|c| c.matches(0b00)).unwrap();
    let last = xcs.classifiers().iter().find(|c| c.matches(0b11)).unwrap();
    assert!(
        (last.prediction - 1000.0).abs() < 1.0,
        "{}",
        last.prediction
    );
    assert!(
        (first.prediction - 710.0).abs() < 1.0,
        "{}",
        first.prediction
    );
    // With `exploit_updates`, exploit steps update both action sets the
    // same way (experience one more, the predictions where they were) and
    // run no GA...
    let before: Vec<_> = xcs.classifiers().to_vec();
    // A GA due at every explore step: exploit steps must still run none.
    xcs.params.theta_ga = 0;
    let ga_runs = xcs.stats().ga_runs;
    let exploit = |xcs: &mut Xcs<f64, 16>| {
        xcs.decide(message(0b00, 2), false).unwrap();
        xcs.reward(0.0, false).unwrap();
        xcs.decide(message(0b11, 2), false).unwrap();
        xcs.reward(1000.0, true).unwrap();
    };
    exploit(&mut xcs);
    assert_eq!(xcs.stats().ga_runs, ga_runs);
    for (now, then) in xcs.classifiers().iter().zip(&before) {
        assert_eq!(now.experience, then.experience + 1);
        assert!((now.prediction - then.prediction).abs() < 1.0);
    }
    // ...and change nothing without (the default), not even an explore
    // step's waiting set that an exploit decision follows.
    let mut frozen = xcs.clone();
    frozen.params.exploit_updates = false;
    frozen.decide(message(0b00, 2), true).unwrap();
    frozen.reward(0.0, false).unwrap();
    let before: Vec<_> = frozen.classifiers().to_vec();
    let ga_runs = frozen.stats().ga_runs;
    frozen.decide(message(0b11, 2), false).unwrap();
    frozen.reward(1000.0, true).unwrap();
    exploit(&mut frozen);
    assert_eq!(frozen.classifiers(), &before[..]);
    assert_eq!(frozen.stats().ga_runs, ga_runs);
}

/// The 6-multiplexer's answer: bits 0 and 1 address one of bits 2 to 5.
fn multiplexer(bits: u32) -> u32 {
    (bits >> (2 + (bits & 3))) & 1
}

/// The 6-multiplexer's figures of one run.
#[derive(Debug)]
struct Run {
    /// The first pair at which the last 1000 exploit answers held 95% / 99% right.
    to_95: Option<u32>,
    to_99: Option<u32>,
    /// The right answers among the last 1000.
    last_1000: u32,
    population: Vec<XcsClassifier<f32>>,
    stats: XcsStats,
}

fn six_multiplexer<S: Strength>(seed: u64, pairs: u32) -> Run {
    let mut xcs: Xcs<S, 400> = Xcs::new(XcsParams::default(), 6, 2, seed).unwrap();
    let mut inputs = Xoshiro128::from_u64(seed ^ 0x5eed);
    let mut window = [false; 1000];
    let (mut right, mut to_95, mut to_99) = (0u32, None, None);
    for pair in 1..=pairs {
        let bits = inputs.next_word() & 63;
        let decision = xcs.decide(message(bits, 6), true).unwrap();
        let reward = if decision.action as u32 == multiplexer(bits) {
            1000.0
        } else {
            0.0
        };
        xcs.reward(S::from_f32(reward), true).unwrap();

        let bits = inputs.next_word() & 63;
        let decision = xcs.decide(message(bits, 6), false).unwrap();
        let hit = decision.action as u32 == multiplexer(bits);
        xcs.reward(S::from_f32(if hit { 1000.0 } else { 0.0 }), true)
            .unwrap();
        let slot = &mut window[(pair % 1000) as usize];
        right -= *slot as u32;
        *slot = hit;
        right += *slot as u32;
        if pair >= 1000 {
            if right >= 950 && to_95.is_none() {
                to_95 = Some(pair);
            }
            if right >= 990 && to_99.is_none() {
                to_99 = Some(pair);
            }
        }
    }
    let population = xcs
        .classifiers()
        .iter()
        .map(XcsClassifier::to_f32)
        .collect();
    Run {
        to_95,
        to_99,
        last_1000: right,
        population,
        stats: xcs.stats(),
    }
}

#[test]
fn the_same_seed_gives_the_same_population() {
    let a = six_multiplexer::<I16F16>(5, 1500);
    let b = six_multiplexer::<I16F16>(5, 1500);
    assert_eq!(a.population, b.population);
    assert_eq!(a.stats, b.stats);
    let c = six_multiplexer::<I16F16>(6, 1500);
    assert_ne!(a.population, c.population);
}

/// Seed 1 of the 6-multiplexer, 10,000 pairs, N = 400. Measured (seeds
/// 1-10, [`figures`]): 95% at 1,123-2,460 pairs (I16F16) and 1,123-2,434
/// (f32), 99% at 1,489-3,420 and 1,535-3,064, seed 1 at 1,338 / 1,912
/// (I16F16) and 1,573 / 2,610 (f32), every run 1,000 of the last 1000; so
/// the thresholds hold with margin and still fail a learner that stops
/// learning.
fn learns<S: Strength>(seed: u64) {
    let run = six_multiplexer::<S>(seed, 10_000);
    let to_95 = run
        .to_95
        .unwrap_or_else(|| panic!("{}: never 95%: {run:?}", S::NAME));
    assert!(to_95 <= 4_000, "{}: 95% only at {to_95}", S::NAME);
    let to_99 = run
        .to_99
        .unwrap_or_else(|| panic!("{}: never 99%: {run:?}", S::NAME));
    assert!(to_99 <= 5_000, "{}: 99% only at {to_99}", S::NAME);
    assert!(
        run.last_1000 >= 990,
        "{}: {} of the last 1000",
        S::NAME,
        run.last_1000
    );
    assert_eq!(run.stats.arith.saturations, 0, "{}", S::NAME);
    let micro: u32 = run.population.iter().map(|c| c.numerosity as u32).sum();
    assert!(micro <= 400);
}

#[test]
fn i16f16_learns_the_six_multiplexer() {
    learns::<I16F16>(1);
}

#[test]
fn f32_learns_the_six_multiplexer() {
    learns::<f32>(1);
}

/// `cargo test --release -p lcs-nostd xcs::tests::figures -- --ignored --nocapture`
#[test]
#[ignore]
fn figures() {
    fn table<S: Strength>() {
        for seed in 1..=10 {
            let start = std::time::Instant::now();
            let run = six_multiplexer::<S>(seed, 10_000);
            let elapsed = start.elapsed();
            // [O] (Kovacs): the 16 optimal rules, the address bits and
            // the addressed bit specified, either action.
            let optimal = run
                .population
                .iter()
                .filter(|c| c.condition.care == 0b11 | 1 << (2 + (c.condition.value & 3)))
                .map(|c| c.numerosity as u32)
                .sum::<u32>();
            let in_o = run
                .population
                .iter()
                .filter(|c| c.condition.care == 0b11 | 1 << (2 + (c.condition.value & 3)))
                .count();
            std::println!(
                "{} seed {seed}: to_95 {:?} to_99 {:?} last_1000 {} macro {} ms/1000 pairs {:.1} sat {} loss {} [O] {} of 16 holding {} of 400",
                S::NAME,
                run.to_95,
                run.to_99,
                run.last_1000,
                run.population.len(),
                elapsed.as_secs_f64() * 1000.0 / 10.0,
                run.stats.arith.saturations,
                run.stats.arith.rounding_losses,
                in_o,
                optimal,
            );
        }
    }
    table::<I16F16>();
    table::<f32>();
    table::<f64>();
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// Whatever the seed, bound, slot count and inputs, the numerosities
    /// sum to the micro count, which stays within `max_population`; single-
    /// and multi-step rewards alike.
    #[test]
    fn numerosities_sum_to_at_most_the_bound(
        seed: u64,
        bound in 1u32..=40,
        actions in 1u8..=5,
        steps in proptest::collection::vec((0u32..256, proptest::bool::ANY, proptest::bool::ANY, 0u16..=1000), 1..400),
    ) {
        let params = XcsParams { max_population: bound, theta_ga: 2, ..XcsParams::default() };
        let mut xcs: Xcs<I16F16, 24> = Xcs::new(params, 8, actions, seed).unwrap();
        for (bits, explore, end, reward) in steps {
            xcs.decide(message(bits, 8), explore).unwrap();
            xcs.reward(I16F16::from_num(reward), end).unwrap();
            let sum: u32 = xcs.classifiers().iter().map(|c| c.numerosity as u32).sum();
            proptest::prop_assert_eq!(sum, xcs.micro_population());
            proptest::prop_assert!(sum <= bound);
            proptest::prop_assert!(xcs.classifiers().iter().all(|c| c.numerosity >= 1 && c.action < actions));
            proptest::prop_assert_eq!(xcs.stats().arith.saturations, 0);
        }
    }
}

#[test]
fn the_targets_multiplexer_run_learns_and_is_reproducible() {
    let params = XcsParams::DEFAULT;
    let fresh = || Box::new(Xcs::<I16F16, 400>::new(params, 6, 2, 1).unwrap());
    let (mut a, mut b) = (fresh(), fresh());
    let mut trials = 0;
    let run = multiplexer::run(&mut a, 3000, 1, |_, trial| {
        trials += 1;
        trial()
    })
    .unwrap();
    assert_eq!(trials, 6000, "every trial goes through the callback");
    assert!(run.pairs_to_99.is_some_and(|p| p < 3000), "{run:?}");
    assert!(run.last_right >= 990, "{run:?}");
    assert_eq!(multiplexer::run(&mut b, 3000, 1, |_, t| t()).unwrap(), run);
    assert_eq!(a.fingerprint(), b.fingerprint());
    // Another input stream gives another run and population.
    let mut c = fresh();
    let other = multiplexer::run(&mut c, 3000, 2, |_, t| t()).unwrap();
    assert_ne!(other.actions, run.actions);
    assert_ne!(c.fingerprint(), a.fingerprint());
    // A learner of another width is refused, not run.
    let mut wide = Box::new(Xcs::<I16F16, 400>::new(params, 7, 2, 1).unwrap());
    assert!(multiplexer::run(&mut wide, 10, 1, |_, t| t()).is_err());
}

#[test]
fn a_restored_population_answers_as_the_learner_it_came_from_and_a_bad_one_is_refused() {
    let mut trained: Xcs<I16F16, 400> = Xcs::new(XcsParams::default(), 6, 2, 3).unwrap();
    let mut inputs = Xoshiro128::from_u64(3);
    for _ in 0..3000 {
        let bits = inputs.next_word() & 63;
        let decision = trained.decide(message(bits, 6), true).unwrap();
        let right = decision.action as u32 == multiplexer(bits);
        trained
            .reward(I16F16::from_num(if right { 1000 } else { 0 }), true)
            .unwrap();
    }
    let snapshot: Vec<_> = trained.classifiers().to_vec();
    let mut loaded: Xcs<I16F16, 400> = Xcs::new(XcsParams::default(), 6, 2, 9).unwrap();
    loaded.restore(&snapshot).unwrap();
    assert_eq!(loaded.fingerprint(), trained.fingerprint());
    assert_eq!(loaded.micro_population(), trained.micro_population());
    let latest = snapshot.iter().map(|c| c.time_stamp).max().unwrap();
    assert!(loaded.stats().explore_steps >= latest);
    for bits in 0..64 {
        let a = trained.answer(message(bits, 6)).unwrap();
        let b = loaded.answer(message(bits, 6)).unwrap();
        assert_eq!(a, b);
    }

    let mut refused = |edit: &dyn Fn(&mut Vec<XcsClassifier<I16F16>>)| {
        let mut bad = snapshot.clone();
        edit(&mut bad);
        let before = loaded.fingerprint();
        assert_eq!(loaded.restore(&bad), Err(XcsError::Population));
        assert_eq!(loaded.fingerprint(), before);
    };
    refused(&|p| p[0].action = 2);
    refused(&|p| p[0].numerosity = 0);
    refused(&|p| p[0].numerosity = 401);
    refused(&|p| p[0].condition.care |= 1 << 6);
    refused(&|p| p[0].condition.value = !p[0].condition.care & 63);
    let mut small: Xcs<I16F16, 4> = Xcs::new(XcsParams::default(), 6, 2, 9).unwrap();
    assert_eq!(small.restore(&snapshot[..5]), Err(XcsError::Population));
    let mut floats: Xcs<f32, 400> = Xcs::new(XcsParams::default(), 6, 2, 9).unwrap();
    let nan = [XcsClassifier::new(
        Ternary::new(0, 0, 6),
        0,
        f32::NAN,
        0.0,
        0.01,
        0,
    )];
    assert_eq!(floats.restore(&nan), Err(XcsError::Population));
}

#[test]
fn an_answer_changes_no_classifier_and_draws_only_when_nothing_matches() {
    let mut xcs: Xcs<I16F16, 16> = Xcs::new(XcsParams::default(), 3, 2, 1).unwrap();
    xcs.restore(&[rule("1##", 1), rule("1##", 0)]).unwrap();
    let before = xcs.fingerprint();
    let matched = xcs.answer(message(0b001, 3)).unwrap();
    assert!(xcs.prediction_of(matched.action).is_some());
    let unmatched = xcs.answer(message(0b000, 3)).unwrap();
    assert_eq!(xcs.prediction_of(unmatched.action), None);
    assert_eq!(xcs.fingerprint(), before);
    assert_eq!(xcs.stats().covers, 0);
    assert_eq!(xcs.stats().exploit_steps, 2);
}
