//! Rule discovery: covering and the Michigan genetic algorithm.
//!
//! Parents are drawn strength-proportionally from the whole population (SCS),
//! crossed at one point over condition + action, and mutated per position.
//! Each offspring takes the mean strength of its parents and replaces a weak
//! classifier chosen by SCS crowding: the weakest of `crowding_subpop` random
//! classifiers, `crowding_factor` times, and of those the one most like the child.

use crate::auction::roulette;
use crate::classifier::{Classifier, Shape};
use crate::condition::Condition;
use crate::message::{mask, Message};
use crate::params::Params;
use crate::rng::Xoshiro128;
use crate::strength::{Arith, Strength};

/// A random condition with `#` at probability `dont_care`.
pub(crate) fn random_condition(bits: u8, dont_care: f32, rng: &mut Xoshiro128) -> Condition {
    let mut care = 0;
    for position in 0..bits {
        if !rng.chance(dont_care) {
            care |= 1 << position;
        }
    }
    Condition::raw(care, rng.next_word(), bits)
}

/// A random action of `bits` bits.
pub(crate) fn random_action(bits: u8, rng: &mut Xoshiro128) -> Message {
    Message::raw(rng.next_word(), bits)
}

/// Actions covering inspects, from a random start, to find one the match set lacks.
const COVER_ACTION_TRIES: u32 = 64;

/// A classifier that matches `message`, with `#` at probability `dont_care`
/// and a random action, preferably one for which `advocated` is false: a
/// cover should try what the match set has not tried.
pub(crate) fn cover<S: Strength>(
    message: Message,
    shape: Shape,
    dont_care: f32,
    strength: S,
    advocated: impl Fn(Message) -> bool,
    rng: &mut Xoshiro128,
) -> Classifier<S> {
    let mut condition = Condition::exact(message);
    for position in 0..message.len() {
        if rng.chance(dont_care) {
            condition.set_symbol(position, None);
        }
    }
    let start = random_action(shape.action_bits, rng);
    let action = (0..COVER_ACTION_TRIES)
        .map(|k| Message::raw(start.bits().wrapping_add(k), start.len()))
        .find(|&a| !advocated(a))
        .unwrap_or(start);
    Classifier {
        condition,
        action,
        strength,
    }
}

/// Two offspring of two parents: one-point crossover (probability
/// `params.crossover`) and mutation.
pub(crate) fn offspring<S: Strength>(
    a: &Classifier<S>,
    b: &Classifier<S>,
    params: &Params,
    rng: &mut Xoshiro128,
    arith: &mut Arith,
) -> [Classifier<S>; 2] {
    let mean = a.strength.add(b.strength, arith).div_count(2);
    let strength = match (params.inherit_strength, params.conserve_strength) {
        (false, _) => S::from_f32(params.initial_strength),
        (true, true) => mean.div_count(2),
        (true, false) => mean,
    };
    let (mut x, mut y) = (Classifier { strength, ..*a }, Classifier { strength, ..*b });
    let condition_bits = a.condition.len();
    let total = condition_bits as u32 + a.action.len() as u32;
    if total > 1 && rng.chance(params.crossover) {
        // Point k in 1..total: positions below k come from the first parent.
        let k = 1 + rng.below(total - 1);
        let low = mask(k.min(condition_bits as u32) as u8);
        let swap_condition = |p: &Condition, q: &Condition| {
            let care = (p.care() & low) | (q.care() & !low);
            let value = (p.value() & low) | (q.value() & !low);
            Condition::raw(care, value, condition_bits)
        };
        // mask(0) is empty: a point inside the condition takes no action bits.
        let action_low = mask(k.saturating_sub(condition_bits as u32) as u8);
        let swap_action = |p: &Message, q: &Message| {
            Message::raw((p.bits() & action_low) | (q.bits() & !action_low), p.len())
        };
        x.condition = swap_condition(&a.condition, &b.condition);
        y.condition = swap_condition(&b.condition, &a.condition);
        x.action = swap_action(&a.action, &b.action);
        y.action = swap_action(&b.action, &a.action);
    }
    mutate(&mut x, params.mutation, rng);
    mutate(&mut y, params.mutation, rng);
    [x, y]
}

/// Each condition position becomes one of the other two symbols, and each
/// action bit flips, with probability `rate`.
fn mutate<S>(classifier: &mut Classifier<S>, rate: f32, rng: &mut Xoshiro128) {
    for position in 0..classifier.condition.len() {
        if rng.chance(rate) {
            let others = match classifier.condition.symbol(position) {
                None => [Some(false), Some(true)],
                Some(bit) => [Some(!bit), None],
            };
            classifier
                .condition
                .set_symbol(position, others[rng.below(2) as usize]);
        }
    }
    let mut flips = 0;
    for position in 0..classifier.action.len() {
        if rng.chance(rate) {
            flips |= 1 << position;
        }
    }
    let action = classifier.action;
    classifier.action = Message::raw(action.bits() ^ flips, action.len());
}

/// A parent drawn strength-proportionally among `len` candidates.
pub(crate) fn select_parent<S: Strength>(
    len: usize,
    strength: impl Fn(usize) -> S,
    rng: &mut Xoshiro128,
) -> usize {
    roulette::<S>(len, |i| strength(i).widen(), rng)
}

/// SCS crowding: the population index an offspring should replace.
pub(crate) fn victim<S: Strength>(
    population: &[Classifier<S>],
    child: &Classifier<S>,
    params: &Params,
    rng: &mut Xoshiro128,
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
        let likeness = similarity(&population[weakest], child);
        if best.is_none_or(|(_, l)| likeness > l) {
            best = Some((weakest, likeness));
        }
    }
    best.map_or(0, |(i, _)| i)
}

/// Number of positions (condition symbols and action bits) two classifiers share.
fn similarity<S>(a: &Classifier<S>, b: &Classifier<S>) -> u32 {
    let len = a.condition.len();
    let same_care = !(a.condition.care() ^ b.condition.care()) & mask(len);
    let same_value = !(a.condition.value() ^ b.condition.value());
    let condition = (same_care & same_value).count_ones();
    let action = (!(a.action.bits() ^ b.action.bits()) & mask(a.action.len())).count_ones();
    condition + action
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(condition: &str, action: &str, strength: f32) -> Classifier<f32> {
        Classifier {
            condition: condition.parse().unwrap(),
            action: Message::from_str_bits(action).unwrap(),
            strength,
        }
    }

    #[test]
    fn crossover_swaps_complementary_halves() {
        let params = Params {
            crossover: 1.0,
            mutation: 0.0,
            ..Params::default()
        };
        let (a, b) = (rule("000000", "00", 10.0), rule("111###", "11", 30.0));
        let mut rng = Xoshiro128::from_u64(4);
        let mut arith = Arith::default();
        for _ in 0..50 {
            let [x, y] = offspring(&a, &b, &params, &mut rng, &mut arith);
            let (x, y) = (
                format!("{}{}", x.condition, x.action),
                format!("{}{}", y.condition, y.action),
            );
            let (pa, pb) = ("00000000", "111###11");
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

    #[test]
    fn offspring_strength_is_the_parents_mean_or_half_of_it() {
        let (a, b) = (rule("01", "1", 10.0), rule("10", "0", 30.0));
        let mut rng = Xoshiro128::from_u64(5);
        let mut arith = Arith::default();
        let scs = Params {
            mutation: 0.0,
            ..Params::default()
        };
        assert_eq!(
            offspring(&a, &b, &scs, &mut rng, &mut arith)[0].strength,
            20.0
        );
        let zcs = Params {
            conserve_strength: true,
            ..scs
        };
        assert_eq!(
            offspring(&a, &b, &zcs, &mut rng, &mut arith)[1].strength,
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
        let a = rule("01#", "10", 1.0);
        let mut rng = Xoshiro128::from_u64(6);
        let [x, _] = offspring(&a, &a, &params, &mut rng, &mut Arith::default());
        for position in 0..3 {
            assert_ne!(x.condition.symbol(position), a.condition.symbol(position));
        }
        assert_eq!(x.action.to_string(), "01");
    }

    #[test]
    fn crowding_replaces_a_weak_look_alike() {
        let params = Params {
            crowding_factor: 8,
            crowding_subpop: 4,
            ..Params::default()
        };
        let mut population = [rule("1111", "1", 50.0); 8];
        population[3] = rule("0000", "0", 0.5);
        population[6] = rule("1110", "1", 0.5);
        let child = rule("1111", "1", 5.0);
        let mut rng = Xoshiro128::from_u64(7);
        let mut hits = [0u32; 8];
        for _ in 0..200 {
            hits[victim(&population, &child, &params, &mut rng)] += 1;
        }
        // Both weak rules are candidates; the one like the child wins.
        assert!(hits[6] > hits[3] * 4, "{hits:?}");
    }

    #[test]
    fn covering_matches_its_message() {
        let shape = Shape::new(8, 3).unwrap();
        let mut rng = Xoshiro128::from_u64(8);
        for bits in 0..100u32 {
            let message = Message::new(bits.wrapping_mul(2_654_435_761), 8).unwrap();
            let rule = cover(message, shape, 0.5, 1.0f32, |a| a.bits() != 5, &mut rng);
            assert!(rule.condition.matches(message));
            assert!(shape.fits(&rule));
            assert_eq!(rule.action.bits(), 5, "the only action not yet advocated");
        }
    }
}
