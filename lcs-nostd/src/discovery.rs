//! Rule discovery: covering and the Michigan genetic algorithm.
//!
//! Parents are drawn strength-proportionally from the whole population (SCS),
//! crossed at one point over condition + action, and mutated per position.
//! Each offspring takes the mean strength of its parents and replaces a weak
//! classifier chosen by SCS crowding: the weakest of `crowding_subpop` random
//! classifiers, `crowding_factor` times, and of those the one most like the child.

use crate::auction::roulette;
use crate::classifier::{Classifier, Shape, MAX_CONDITIONS};
use crate::condition::Ternary;
use crate::message::{mask, Message};
use crate::params::Params;
use crate::rng::EngineRng;
use crate::strength::{Arith, Strength};

/// A random ternary string of `bits` positions with `#` at probability `dont_care`.
fn random_ternary(bits: u8, dont_care: f32, rng: &mut impl EngineRng) -> Ternary {
    let mut care = 0;
    for position in 0..bits {
        if !rng.chance(dont_care) {
            care |= 1 << position;
        }
    }
    Ternary::new(care, rng.next_u32(), bits)
}

/// The `#` positions of a new action: each at probability `pass_through`
/// (none, and no draw, when it is 0).
fn pass_through_care(bits: u8, pass_through: f32, rng: &mut impl EngineRng) -> u32 {
    if pass_through <= 0.0 {
        return mask(bits);
    }
    let mut care = 0;
    for position in 0..bits {
        if !rng.chance(pass_through) {
            care |= 1 << position;
        }
    }
    care
}

/// A random action: `#` (pass-through) at probability `params.pass_through`,
/// or `#` throughout for a forwarding shape.
pub(crate) fn random_action(shape: Shape, params: &Params, rng: &mut impl EngineRng) -> Ternary {
    if shape.forwards() {
        return Ternary::default();
    }
    let bits = shape.action_bits();
    let care = pass_through_care(bits, params.pass_through, rng);
    Ternary::new(care, rng.next_u32(), bits)
}

/// A random classifier of `shape` (SCS initialisation).
pub(crate) fn random_classifier<S: Strength>(
    shape: Shape,
    params: &Params,
    strength: S,
    rng: &mut impl EngineRng,
) -> Classifier<S> {
    let mut conditions = [Ternary::default(); MAX_CONDITIONS];
    for condition in &mut conditions[..shape.conditions() as usize] {
        *condition = random_ternary(shape.condition_bits(), params.dont_care, rng);
    }
    let action = random_action(shape, params, rng);
    Classifier {
        conditions,
        action,
        strength,
    }
}

/// Actions covering inspects, from a random start, to find one the match set lacks.
const COVER_ACTION_TRIES: u32 = 64;

/// A classifier that matches the message list `list`: each condition copies a
/// message of the list (drawn at random, the second another than the first
/// when the list has two or more) with `#` at probability `dont_care`. Its
/// action is random (`#` at probability `pass_through`), preferably one whose
/// posted message `advocated` says the match set does not post yet: a cover
/// should try what the match set has not tried. Returns the classifier and
/// the list index its first condition copies.
pub(crate) fn cover<S: Strength>(
    list: &[Message],
    shape: Shape,
    params: &Params,
    strength: S,
    advocated: impl Fn(Message) -> bool,
    rng: &mut impl EngineRng,
) -> (Classifier<S>, usize) {
    let mut conditions = [Ternary::default(); MAX_CONDITIONS];
    let mut first = 0;
    for (k, condition) in conditions[..shape.conditions() as usize]
        .iter_mut()
        .enumerate()
    {
        let index = match (k, list.len()) {
            (_, 0 | 1) => 0,
            (0, len) => rng.below(len as u32) as usize,
            (_, len) => {
                let other = rng.below(len as u32 - 1) as usize;
                other + (other >= first) as usize
            }
        };
        if k == 0 {
            first = index;
        }
        let message = list.get(index).map_or(0, |m| m.bits());
        let mut care = mask(shape.condition_bits());
        for position in 0..shape.condition_bits() {
            if rng.chance(params.dont_care) {
                care &= !(1 << position);
            }
        }
        *condition = Ternary::new(care, message, shape.condition_bits());
    }
    let source = list.get(first).map_or(0, |m| m.bits());
    if shape.forwards() {
        let rule = Classifier {
            conditions,
            action: Ternary::default(),
            strength,
        };
        return (rule, first);
    }
    let care = pass_through_care(shape.action_bits(), params.pass_through, rng);
    let start = rng.next_u32();
    let posted = |value: u32| {
        Message::raw(
            Ternary::new(care, value, shape.action_bits()).resolve(source, shape.action_bits()),
            shape.action_bits(),
        )
    };
    let value = (0..COVER_ACTION_TRIES)
        .map(|k| start.wrapping_add(k))
        .find(|&v| !advocated(posted(v)))
        .unwrap_or(start);
    let rule = Classifier {
        conditions,
        action: Ternary::new(care, value, shape.action_bits()),
        strength,
    };
    (rule, first)
}

/// The messages each condition of a parent matched: what niche mutation keeps
/// its offspring matching.
pub(crate) type Niche = [u32; MAX_CONDITIONS];

/// Two offspring of two parents: one-point crossover (probability
/// `params.crossover`) over the conditions and the action, then mutation.
/// With `niches` (the messages parent `a`'s and parent `b`'s conditions
/// matched), condition mutation is XCS's niche mutation: a `0` or `1`
/// becomes `#`, and a `#` the matched message's bit, so the offspring stays
/// in the niche and only its generality changes.
pub(crate) fn offspring<S: Strength>(
    a: &Classifier<S>,
    b: &Classifier<S>,
    shape: Shape,
    params: &Params,
    niches: Option<[Niche; 2]>,
    rng: &mut impl EngineRng,
    arith: &mut Arith,
) -> [Classifier<S>; 2] {
    let mean = a.strength.add(b.strength, arith).div_count(2);
    let strength = match (params.inherit_strength, params.conserve_strength) {
        (false, _) => S::from_f32(params.initial_strength),
        (true, true) => mean.div_count(2),
        (true, false) => mean,
    };
    let (mut x, mut y) = (Classifier { strength, ..*a }, Classifier { strength, ..*b });
    let condition_bits = shape.condition_bits() as u32;
    let condition_positions = shape.condition_positions();
    let total = condition_positions + shape.action_bits() as u32;
    if total > 1 && rng.chance(params.crossover) {
        // Point k in 1..total: positions below k come from the first parent.
        let k = 1 + rng.below(total - 1);
        let swap = |p: &Ternary, q: &Ternary, low: u32, len: u8| {
            Ternary::new(
                (p.care & low) | (q.care & !low),
                (p.value & low) | (q.value & !low),
                len,
            )
        };
        for j in 0..shape.conditions() as usize {
            let before = (j as u32) * condition_bits;
            // mask(0) is empty: a point before this condition takes none of it.
            let low = mask(k.saturating_sub(before).min(condition_bits) as u8);
            x.conditions[j] = swap(
                &a.conditions[j],
                &b.conditions[j],
                low,
                shape.condition_bits(),
            );
            y.conditions[j] = swap(
                &b.conditions[j],
                &a.conditions[j],
                low,
                shape.condition_bits(),
            );
        }
        let action_low = mask(k.saturating_sub(condition_positions) as u8);
        x.action = swap(&a.action, &b.action, action_low, shape.action_bits());
        y.action = swap(&b.action, &a.action, action_low, shape.action_bits());
    }
    mutate(&mut x, shape, params, niches.map(|n| n[0]), rng);
    mutate(&mut y, shape, params, niches.map(|n| n[1]), rng);
    [x, y]
}

/// The symbol at `position`: `Some(bit)`, or `None` for `#`.
fn symbol(t: &Ternary, position: u8) -> Option<bool> {
    let bit = 1u32 << position;
    (t.care & bit != 0).then_some(t.value & bit != 0)
}

/// `t` with `symbol` at `position`.
fn with_symbol(t: Ternary, position: u8, symbol: Option<bool>) -> Ternary {
    let bit = 1u32 << position;
    let (mut care, mut value) = (t.care & !bit, t.value & !bit);
    if let Some(one) = symbol {
        care |= bit;
        value |= (one as u32) << position;
    }
    Ternary { care, value }
}

/// Moves each position of `t` to one of the other two symbols with
/// probability `rate`.
fn mutate_ternary(t: &mut Ternary, len: u8, rate: f32, rng: &mut impl EngineRng) {
    for position in 0..len {
        if rng.chance(rate) {
            let others = match symbol(t, position) {
                None => [Some(false), Some(true)],
                Some(bit) => [Some(!bit), None],
            };
            *t = with_symbol(*t, position, others[rng.below(2) as usize]);
        }
    }
}

/// Niche mutation: each position of `t`, with probability `rate`, goes from
/// `0` or `1` to `#`, or from `#` to the bit of `message`.
fn mutate_in_niche(t: &mut Ternary, len: u8, message: u32, rate: f32, rng: &mut impl EngineRng) {
    for position in 0..len {
        if rng.chance(rate) {
            let generalised = match symbol(t, position) {
                Some(_) => None,
                None => Some(message >> position & 1 == 1),
            };
            *t = with_symbol(*t, position, generalised);
        }
    }
}

/// Each condition position becomes one of the other two symbols with
/// probability `params.mutation` (or, in a `niche`, moves between its
/// message's bit and `#`); each action position too when pass-through is
/// on, otherwise each action bit flips (a `#` stays).
fn mutate<S>(
    classifier: &mut Classifier<S>,
    shape: Shape,
    params: &Params,
    niche: Option<Niche>,
    rng: &mut impl EngineRng,
) {
    let rate = params.mutation;
    for (k, condition) in classifier.conditions[..shape.conditions() as usize]
        .iter_mut()
        .enumerate()
    {
        match niche {
            Some(messages) => {
                mutate_in_niche(condition, shape.condition_bits(), messages[k], rate, rng)
            }
            None => mutate_ternary(condition, shape.condition_bits(), rate, rng),
        }
    }
    if shape.forwards() {
        return;
    }
    if params.pass_through > 0.0 {
        mutate_ternary(&mut classifier.action, shape.action_bits(), rate, rng);
        return;
    }
    let mut flips = 0;
    for position in 0..shape.action_bits() {
        if rng.chance(rate) {
            flips |= 1 << position;
        }
    }
    let action = classifier.action;
    classifier.action = Ternary {
        care: action.care,
        value: (action.value ^ flips) & action.care,
    };
}

/// A parent drawn strength-proportionally among `len` candidates.
pub(crate) fn select_parent<S: Strength>(
    len: usize,
    strength: impl Fn(usize) -> S,
    rng: &mut impl EngineRng,
) -> usize {
    roulette::<S>(len, |i| strength(i).widen(), rng)
}

/// SCS crowding: the population index an offspring should replace.
pub(crate) fn victim<S: Strength>(
    population: &[Classifier<S>],
    child: &Classifier<S>,
    shape: Shape,
    params: &Params,
    rng: &mut impl EngineRng,
) -> usize {
    let n = population.len() as u32;
    let mut best = None::<(usize, u32)>;
    for _ in 0..params.crowding_factor {
        let mut weakest = rng.below(n) as usize;
        // Kept in a register: the loop runs `crowding_subpop` times per candidate.
        let mut weakest_strength = population[weakest].strength;
        for _ in 1..params.crowding_subpop {
            let candidate = rng.below(n) as usize;
            let strength = population[candidate].strength;
            if strength < weakest_strength {
                weakest = candidate;
                weakest_strength = strength;
            }
        }
        let likeness = similarity(&population[weakest], child, shape);
        if best.is_none_or(|(_, l)| likeness > l) {
            best = Some((weakest, likeness));
        }
    }
    best.map_or(0, |(i, _)| i)
}

/// Number of positions (condition symbols and action symbols) two classifiers share.
fn similarity<S>(a: &Classifier<S>, b: &Classifier<S>, shape: Shape) -> u32 {
    let same = |p: &Ternary, q: &Ternary, len: u8| {
        let same_care = !(p.care ^ q.care) & mask(len);
        let same_value = !(p.value ^ q.value);
        (same_care & same_value).count_ones()
    };
    let conditions: u32 = (0..shape.conditions() as usize)
        .map(|j| same(&a.conditions[j], &b.conditions[j], shape.condition_bits()))
        .sum();
    conditions + same(&a.action, &b.action, shape.action_bits())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Xoshiro128;

    fn rule(text: &str, strength: f32) -> Classifier<f32> {
        Classifier::parse(text, strength).unwrap()
    }

    fn shown(c: &Classifier<f32>, shape: Shape) -> String {
        let text = c.display(shape).to_string();
        let (rule, _) = text.split_once("  S=").unwrap();
        rule.replace([' ', ':', '&'], "")
    }

    #[test]
    fn crossover_swaps_complementary_halves() {
        let params = Params {
            crossover: 1.0,
            mutation: 0.0,
            ..Params::default()
        };
        for (shape, pa, pb) in [
            (Shape::new(6, 2).unwrap(), "000000 : 00", "111### : 11"),
            (
                Shape::with_conditions(2, 3, 2).unwrap(),
                "000 & 000 : 00",
                "111 & ### : 11",
            ),
        ] {
            let (a, b) = (rule(pa, 10.0), rule(pb, 30.0));
            let (pa, pb) = (shown(&a, shape), shown(&b, shape));
            let mut rng = Xoshiro128::from_u64(4);
            let mut arith = Arith::default();
            for _ in 0..50 {
                let [x, y] = offspring(&a, &b, shape, &params, None, &mut rng, &mut arith);
                let (x, y) = (shown(&x, shape), shown(&y, shape));
                // One cut point: x is a prefix of a then a suffix of b, y the reverse.
                let k = x
                    .bytes()
                    .zip(pa.bytes())
                    .take_while(|(c, p)| c == p)
                    .count();
                assert!((1..8).contains(&k), "{x}");
                assert_eq!(&x[k..], &pb[k..]);
                assert_eq!(&y[..k], &pb[..k]);
                assert_eq!(&y[k..], &pa[k..]);
            }
        }
    }

    #[test]
    fn offspring_strength_is_the_parents_mean_or_half_of_it() {
        let shape = Shape::new(2, 1).unwrap();
        let (a, b) = (rule("01 : 1", 10.0), rule("10 : 0", 30.0));
        let mut rng = Xoshiro128::from_u64(5);
        let mut arith = Arith::default();
        let scs = Params {
            mutation: 0.0,
            ..Params::default()
        };
        assert_eq!(
            offspring(&a, &b, shape, &scs, None, &mut rng, &mut arith)[0].strength,
            20.0
        );
        let zcs = Params {
            conserve_strength: true,
            ..scs
        };
        assert_eq!(
            offspring(&a, &b, shape, &zcs, None, &mut rng, &mut arith)[1].strength,
            10.0
        );
    }

    #[test]
    fn full_mutation_changes_every_position() {
        let params = Params {
            crossover: 0.0,
            mutation: 1.0,
            ..Params::default()
        };
        let shape = Shape::new(3, 2).unwrap();
        let a = rule("01# : 10", 1.0);
        let mut rng = Xoshiro128::from_u64(6);
        let [x, _] = offspring(
            &a,
            &a,
            shape,
            &params,
            None,
            &mut rng,
            &mut Arith::default(),
        );
        for position in 0..3 {
            assert_ne!(
                symbol(&x.conditions[0], position),
                symbol(&a.conditions[0], position)
            );
        }
        assert_eq!(x.action.with_len(2).to_string(), "01");
        // With pass-through on, actions mutate over {0, 1, #} too.
        let ternary = Params {
            pass_through: 0.5,
            ..params
        };
        let [y, _] = offspring(
            &a,
            &a,
            shape,
            &ternary,
            None,
            &mut rng,
            &mut Arith::default(),
        );
        for position in 0..2 {
            assert_ne!(symbol(&y.action, position), symbol(&a.action, position));
        }
    }

    #[test]
    fn niche_mutation_keeps_the_offspring_in_the_niche() {
        let params = Params {
            crossover: 0.0,
            mutation: 0.5,
            ..Params::default()
        };
        let shape = Shape::new(6, 1).unwrap();
        let message = Message::from_str_bits("011010").unwrap();
        let a = rule("01#0#0 : 1", 1.0);
        let mut rng = Xoshiro128::from_u64(9);
        let niche = [message.bits(), 0];
        let mut changed = false;
        for _ in 0..100 {
            let [x, _] = offspring(
                &a,
                &a,
                shape,
                &params,
                Some([niche; 2]),
                &mut rng,
                &mut Arith::default(),
            );
            assert!(
                x.conditions[0].matches_bits(message.bits()),
                "{}",
                x.display(shape)
            );
            changed |= x.conditions[0] != a.conditions[0];
        }
        assert!(changed);
    }

    #[test]
    fn crowding_replaces_a_weak_look_alike() {
        let params = Params {
            crowding_factor: 8,
            crowding_subpop: 4,
            ..Params::default()
        };
        let shape = Shape::new(4, 1).unwrap();
        let mut population = [rule("1111 : 1", 50.0); 8];
        population[3] = rule("0000 : 0", 0.5);
        population[6] = rule("1110 : 1", 0.5);
        let child = rule("1111 : 1", 5.0);
        let mut rng = Xoshiro128::from_u64(7);
        let mut hits = [0u32; 8];
        for _ in 0..200 {
            hits[victim(&population, &child, shape, &params, &mut rng)] += 1;
        }
        // Both weak rules are candidates; the one like the child wins.
        assert!(hits[6] > hits[3] * 4, "{hits:?}");
    }

    #[test]
    fn covering_matches_its_list() {
        let params = Params {
            dont_care: 0.5,
            ..Params::default()
        };
        let shape = Shape::new(8, 3).unwrap();
        let mut rng = Xoshiro128::from_u64(8);
        for bits in 0..100u32 {
            let message = Message::new(bits.wrapping_mul(2_654_435_761), 8).unwrap();
            let (rule, first) = cover(
                &[message],
                shape,
                &params,
                1.0f32,
                |a| a.bits() != 5,
                &mut rng,
            );
            assert_eq!(first, 0);
            assert!(rule.conditions[0].matches_bits(message.bits()));
            assert!(shape.fits(&rule));
            assert_eq!(rule.action.value, 5, "the only action not yet advocated");
        }
        // Two conditions copy two different messages of the list.
        let two = Shape::with_conditions(2, 4, 4).unwrap();
        let list = [
            Message::from_str_bits("0001").unwrap(),
            Message::from_str_bits("0010").unwrap(),
            Message::from_str_bits("0100").unwrap(),
        ];
        let exact = Params {
            dont_care: 0.0,
            pass_through: 1.0,
            ..params
        };
        for _ in 0..50 {
            let (rule, first) = cover(&list, two, &exact, 1.0f32, |_| false, &mut rng);
            assert!(two.fits(&rule));
            let copied: Vec<usize> = rule.conditions[..2]
                .iter()
                .map(|c| list.iter().position(|m| c.matches_bits(m.bits())).unwrap())
                .collect();
            assert_eq!(copied[0], first);
            assert_ne!(copied[0], copied[1]);
            // All pass-through: it posts the first matched message.
            assert_eq!(rule.post(list[first].bits(), two), list[first]);
        }
    }
}
