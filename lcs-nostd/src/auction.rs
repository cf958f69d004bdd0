//! The auction: bids (eq. 1), bid noise, and the choice of the winning action.

use crate::classifier::{Classifier, Shape};
use crate::params::Selection;
use crate::rates::Rates;
use crate::rng::EngineRng;
use crate::strength::{Arith, Strength};

/// Eq. 1, `B = C_bid * S * sigma'`, with `sigma' = 1 - w + w * sigma` the
/// weighted specificity (`w = 1` gives the paper's `sigma`). A classifier
/// without strength (a penalty can take it below zero) bids nothing.
#[cfg(test)]
pub(crate) fn bid<S: Strength>(
    classifier: &Classifier<S>,
    shape: Shape,
    rates: &Rates<S>,
    arith: &mut Arith,
) -> S {
    let rate = bid_rate(classifier, shape, rates, arith);
    bid_at(classifier.strength, rate, arith)
}

/// Eq. 1 on `strength` for a classifier of bid rate `rate` ([`bid_rate`]).
#[inline]
pub(crate) fn bid_at<S: Strength>(strength: S, rate: S, arith: &mut Arith) -> S {
    if strength <= S::ZERO {
        return S::ZERO;
    }
    strength.portion(rate, arith)
}

/// Eq. 1's `C_bid * sigma'`: what a classifier bids per unit of strength.
/// It depends on the conditions alone, so a system keeps it with each rule
/// rather than dividing for the specificity at every bid.
pub(crate) fn bid_rate<S: Strength>(
    classifier: &Classifier<S>,
    shape: Shape,
    rates: &Rates<S>,
    arith: &mut Arith,
) -> S {
    let specificity = classifier.specificity(shape);
    if rates.unit_bid_factors {
        // Factors in [0, 1]: the product with sigma is in [0, 1], `weighted`
        // in [0, 2] and the rate in [0, 2], all in range: nothing to test.
        let weighted = rates
            .generality_floor
            .add(specificity.mul_in_range(rates.specificity_weight), arith);
        rates.bid_coefficient.mul_in_range(weighted)
    } else {
        let weighted = rates
            .generality_floor
            .add(specificity.mul(rates.specificity_weight, arith), arith);
        rates.bid_coefficient.mul(weighted, arith)
    }
}

/// The bid as the auction sees it on a learning step that does not pick
/// uniformly: `B * (1 + noise * N(0,1))`, never below zero.
pub(crate) fn noisy_bid<S: Strength>(
    bid: S,
    noise: S,
    rng: &mut impl EngineRng,
    arith: &mut Arith,
) -> S {
    if noise == S::ZERO {
        return bid.max_of(S::ZERO);
    }
    let deviation = S::from_q16(rng.normal_q16()).mul(noise, arith);
    bid.add(bid.mul(deviation, arith), arith).max_of(S::ZERO)
}

/// The slot of the winning bid among `bids`, a match set's auction bids
/// under [`Credit::Winner`](crate::params::Credit::Winner).
pub(crate) fn choose_winner<S: Strength>(
    bids: &[S],
    selection: Option<Selection>,
    rng: &mut impl EngineRng,
) -> usize {
    pick::<S>(bids.len(), |i| bids[i].widen(), selection, rng)
}

/// The distinct actions of a match set under
/// [`Credit::ActionSet`](crate::params::Credit::ActionSet), in the order
/// they first appear, each with the sums of its auction bids and of its
/// noise-free bids and the top slot by each (the first on ties). Built in
/// one pass over the match set's bids, so the greedy choice costs no second
/// one (an exploit step builds the noise-free sums too, and reads neither).
pub(crate) struct ActionSums<S: Strength, const N: usize> {
    actions: heapless::Vec<ActionSum<S>, N>,
}

/// One action's sums and top slots, by auction bid (`offered`) and by
/// noise-free bid (`clean`). Flat, so that an entry takes 32 bytes with
/// `I16F16` rather than 40: the table has room for N actions, on the stack.
struct ActionSum<S: Strength> {
    offered_total: S::Wide,
    clean_total: S::Wide,
    offered_bid: S,
    clean_bid: S,
    posted: u32,
    offered_top: u16,
    clean_top: u16,
}

/// Adds `bid`, of match-set slot `slot`, to a sum whose highest bid so far
/// is `top_bid`, of slot `top`.
fn add_to<S: Strength>(total: &mut S::Wide, (top, top_bid): (&mut u16, &mut S), slot: u16, bid: S) {
    *total = *total + bid.widen();
    if bid > *top_bid {
        *top = slot;
        *top_bid = bid;
    }
}

impl<S: Strength, const N: usize> ActionSums<S, N> {
    pub(crate) const fn new() -> Self {
        Self {
            actions: heapless::Vec::new(),
        }
    }

    /// Adds match-set slot `slot`, which posts `posted`, with its auction
    /// bid `offered` and its noise-free bid `clean`.
    pub(crate) fn add(&mut self, slot: usize, posted: u32, offered: S, clean: S) {
        // A slot of a match set of at most N <= u16::MAX rules (a system's bound).
        let slot = slot as u16;
        match self.actions.iter_mut().find(|a| a.posted == posted) {
            Some(a) => {
                add_to(
                    &mut a.offered_total,
                    (&mut a.offered_top, &mut a.offered_bid),
                    slot,
                    offered,
                );
                add_to(
                    &mut a.clean_total,
                    (&mut a.clean_top, &mut a.clean_bid),
                    slot,
                    clean,
                );
            }
            // Cannot overflow: there are at most N matched classifiers.
            None => {
                let _ = self.actions.push(ActionSum {
                    offered_total: offered.widen(),
                    clean_total: clean.widen(),
                    offered_bid: offered,
                    clean_bid: clean,
                    posted,
                    offered_top: slot,
                    clean_top: slot,
                });
            }
        }
    }

    /// The top slot (by auction bid) of the action drawn on the sums of
    /// the auction bids; 0 when nothing was added.
    pub(crate) fn choose(&self, selection: Option<Selection>, rng: &mut impl EngineRng) -> usize {
        let actions = &self.actions;
        let chosen = pick::<S>(actions.len(), |i| actions[i].offered_total, selection, rng);
        actions.get(chosen).map_or(0, |a| a.offered_top as usize)
    }

    /// The greedy choice: the top slot (by noise-free bid) of the action of
    /// the highest sum of noise-free bids; 0 when nothing was added.
    pub(crate) fn greedy(&self) -> usize {
        let actions = &self.actions;
        let best = highest::<S>(actions.len(), |i| actions[i].clean_total);
        actions.get(best).map_or(0, |a| a.clean_top as usize)
    }
}

/// Index of the highest of `value(0..len)` (`selection == None` or
/// `HighestBid`), a value-proportional draw (`Roulette`) or a uniform one.
fn pick<S: Strength>(
    len: usize,
    value: impl Fn(usize) -> S::Wide,
    selection: Option<Selection>,
    rng: &mut impl EngineRng,
) -> usize {
    match selection {
        None | Some(Selection::HighestBid) => highest::<S>(len, value),
        Some(Selection::Roulette) => roulette::<S>(len, value, rng),
        Some(Selection::Uniform) => rng.below(len as u32) as usize,
    }
}

/// Index of the highest of `value(0..len)`, the first on ties.
fn highest<S: Strength>(len: usize, value: impl Fn(usize) -> S::Wide) -> usize {
    let mut best = 0;
    for i in 1..len {
        if value(i) > value(best) {
            best = i;
        }
    }
    best
}

/// A draw proportional to the non-negative values `value(0..len)`;
/// uniform when they are all zero.
pub(crate) fn roulette<S: Strength>(
    len: usize,
    value: impl Fn(usize) -> S::Wide,
    rng: &mut impl EngineRng,
) -> usize {
    let positive = |i: usize| {
        let v = value(i);
        if v > S::WIDE_ZERO {
            v
        } else {
            S::WIDE_ZERO
        }
    };
    let total = (0..len).fold(S::WIDE_ZERO, |t, i| t + positive(i));
    if total <= S::WIDE_ZERO {
        return rng.below(len as u32) as usize;
    }
    let mut point = S::wide_scale_u32(total, rng.next_u32());
    for i in 0..len {
        let v = positive(i);
        if point < v {
            return i;
        }
        point = point - v;
    }
    // Rounding can leave the point just past the last positive value.
    (0..len)
        .rev()
        .find(|&i| positive(i) > S::WIDE_ZERO)
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::rng::Xoshiro128;
    use crate::strength::Sealed;
    use fixed::types::I16F16;

    fn rule<S: Strength>(condition: &str, action: &str, strength: f32) -> Classifier<S> {
        Classifier::parse(&format!("{condition} : {action}"), S::from_f32(strength)).unwrap()
    }

    const SHAPE: fn() -> Shape = || Shape::new(4, 1).unwrap();

    fn eq1<S: Strength>() {
        let mut arith = Arith::default();
        // B = 0.1 * 20 * (3/4) = 1.5
        let paper = Params {
            bid_coefficient: 0.1,
            specificity_weight: 1.0,
            ..Params::default()
        };
        let eq1 = Rates::from_params(&paper);
        let b = bid(&rule::<S>("1#01", "0", 20.0), SHAPE(), &eq1, &mut arith);
        assert!((b.to_f32() - 1.5).abs() < 1e-3, "{b}");
        // A fully general rule bids nothing.
        assert_eq!(
            bid(&rule::<S>("####", "0", 20.0), SHAPE(), &eq1, &mut arith),
            S::ZERO
        );
        // Half weight: sigma' = 0.5 + 0.5 * 0.75 = 0.875, B = 0.1 * 20 * 0.875 = 1.75.
        let half = Rates::from_params(&Params {
            specificity_weight: 0.5,
            ..paper
        });
        let b = bid(&rule::<S>("1#01", "0", 20.0), SHAPE(), &half, &mut arith);
        assert!((b.to_f32() - 1.75).abs() < 1e-3, "{b}");
    }

    #[test]
    fn eq1_by_hand() {
        eq1::<I16F16>();
        eq1::<f64>();
    }

    /// The table of a match set given as (posted, auction bid, noise-free
    /// bid) per slot.
    fn sums(slots: &[(u32, f32, f32)]) -> ActionSums<f32, 3> {
        let mut actions = ActionSums::new();
        for (slot, &(posted, offered, clean)) in slots.iter().enumerate() {
            actions.add(slot, posted, offered, clean);
        }
        actions
    }

    #[test]
    fn highest_bid_and_action_sums() {
        let mut rng = Xoshiro128::from_u64(1);
        assert_eq!(choose_winner(&[3.0, 2.0, 2.5], None, &mut rng), 0);
        // Action 1 totals 4.5 against 3: its top bidder (slot 2) leads it.
        let actions = sums(&[(0, 3.0, 3.0), (1, 2.0, 2.0), (1, 2.5, 2.5)]);
        assert_eq!(actions.choose(None, &mut rng), 2);
        assert_eq!(actions.greedy(), 2);
        // The greedy choice reads the noise-free bids: here action 0 leads
        // them, while the auction's bids favour action 1.
        let actions = sums(&[(0, 1.0, 3.0), (1, 2.0, 1.0), (1, 2.5, 1.5)]);
        assert_eq!(actions.choose(None, &mut rng), 2);
        assert_eq!(actions.greedy(), 0);
        // Ties go to the first action, and within it to the first slot.
        let actions = sums(&[(1, 1.0, 1.0), (0, 2.0, 2.0), (1, 1.0, 1.0)]);
        assert_eq!(actions.choose(None, &mut rng), 0);
        assert_eq!(actions.greedy(), 0);
    }

    #[test]
    fn an_action_entry_takes_32_bytes() {
        assert_eq!(core::mem::size_of::<ActionSum<I16F16>>(), 32);
    }

    #[test]
    fn roulette_follows_the_values() {
        let mut rng = Xoshiro128::from_u64(2);
        let values = [I16F16::from_f32(1.0), I16F16::ZERO, I16F16::from_f32(3.0)];
        let mut hits = [0u32; 3];
        for _ in 0..4000 {
            hits[roulette::<I16F16>(3, |i| values[i].widen(), &mut rng)] += 1;
        }
        assert_eq!(hits[1], 0);
        assert!((2700..3300).contains(&hits[2]), "{hits:?}");
        assert!(roulette::<f32>(2, |_| 0.0, &mut rng) < 2);
        // Totals beyond the type's range still draw fairly.
        let big = [I16F16::MAX; 400];
        let draws: Vec<usize> = (0..400)
            .map(|_| roulette::<I16F16>(400, |i| big[i].widen(), &mut rng))
            .collect();
        assert!(draws.iter().any(|&d| d >= 200));
    }

    #[test]
    fn noise_keeps_bids_non_negative() {
        let mut rng = Xoshiro128::from_u64(3);
        let mut arith = Arith::default();
        for _ in 0..1000 {
            assert!(noisy_bid(1.0f32, 5.0, &mut rng, &mut arith) >= 0.0);
        }
        assert_eq!(noisy_bid(2.0f32, 0.0, &mut rng, &mut arith), 2.0);
    }
}
