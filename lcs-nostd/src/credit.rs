//! Apportionment of credit: payments, reward, taxes and the bucket brigade
//! (eqs. 2 to 5 of the paper).
//!
//! On a learning step, with `B_i` the bid of eq. 1:
//! - each winner pays its bid (eq. 2): `S <- S - B`;
//! - the previous step's winners share `discount * sum(B)` (the bucket brigade);
//! - matched losers pay the bid tax (eq. 4): `S <- S - Tax_bid * B`;
//! - classifiers that matched nothing pay the life tax (eq. 3): `S <- S (1 - Tax_life)`.
//!
//! The reward of eq. 2 arrives separately, once the environment has answered,
//! and is shared among the winners. That is [`settle`], the implicit brigade
//! of a single system in a multi-step task (ZCS): the bid pays the previous
//! step's winners.
//!
//! [`settle_after_income`] is the explicit brigade of a message-passing
//! system, where the suppliers are the posters of the messages a winner
//! matched: the winners first receive the cycle's income (the trainer's
//! reward, where it is given, and what the consumers of their message paid),
//! then pay their bid, taken on that strength, to their suppliers. A chain
//! whose auctions all ran before the outcome was known so passes the outcome
//! down within the cycle.

use crate::auction::bid_at;
use crate::classifier::Classifier;
use crate::rates::Rates;
use crate::strength::{Arith, Strength};

/// Applies eqs. 2 to 4 for one step. `matched` and `winners` are ascending
/// population indices, `winners` a subset of `matched`; `bid_rates` holds
/// each classifier's bid rate ([`bid_rate`](crate::auction::bid_rate)).
pub(crate) fn settle<S: Strength>(
    (population, bid_rates): (&mut [Classifier<S>], &[S]),
    matched: &[u16],
    winners: &[u16],
    previous: &[u16],
    rates: &Rates<S>,
    arith: &mut Arith,
) {
    let mut paid = S::ZERO;
    charge(
        (population, bid_rates),
        (matched, winners),
        rates,
        arith,
        |winner, b, arith| {
            winner.strength = winner.strength.sub(b, arith);
            paid = paid.add(b, arith);
        },
    );
    let passed_back = paid.portion(rates.discount, arith);
    share(population, previous, passed_back, arith);
}

/// Settles a message-passing cycle, given the match set and the winners
/// (ascending population indices, the winners a subset of the match set).
/// Each winner pays its bid (eq. 1 on its strength before the cycle) and
/// takes its share of `income` (eq. 2: `S <- S - B + R`); matched losers pay
/// the bid tax (eq. 4) and the others the life tax (eq. 3). `paid` gets each
/// winner's index and what its suppliers are owed: its bid, but no more than
/// it was itself paid this cycle, times `discount`. A consumer passes on only
/// what it earned, so the brigade carries the cycle's outcome down its chain
/// instead of the consumer's standing strength. Under
/// [`Brigade::Bid`](crate::params::Brigade::Bid) (`rates.pays_bid`) it owes
/// its whole bid times `discount`, whatever it earned (Holland's brigade).
pub(crate) fn settle_after_income<S: Strength>(
    (population, bid_rates): (&mut [Classifier<S>], &[S]),
    (matched, winners): (&[u16], &[u16]),
    income: S,
    rates: &Rates<S>,
    arith: &mut Arith,
    mut paid: impl FnMut(u16, S, &mut Arith),
) {
    let share = if winners.is_empty() {
        S::ZERO
    } else {
        income.div_count(winners.len() as u32)
    };
    let mut order = winners.iter();
    charge(
        (population, bid_rates),
        (matched, winners),
        rates,
        arith,
        |winner, b, arith| {
            winner.strength = winner.strength.sub(b, arith).add(share, arith);
            let passed = if rates.pays_bid {
                b
            } else {
                b.min_of(share.max_of(S::ZERO))
            };
            if let Some(&index) = order.next() {
                let owed = passed.portion(rates.discount, arith);
                paid(index, owed, arith);
            }
        },
    );
}

/// The taxes of a step (eq. 4 on matched losers, eq. 3 on the others) and,
/// for each winner in order, `winner` with its bid (eq. 1; `bid_rates` is
/// parallel to `population`). Walks the match set and taxes the unmatched
/// runs between its members in tight loops, rather than testing every
/// classifier for membership.
fn charge<S: Strength>(
    (population, bid_rates): (&mut [Classifier<S>], &[S]),
    (matched, winners): (&[u16], &[u16]),
    rates: &Rates<S>,
    arith: &mut Arith,
    mut winner: impl FnMut(&mut Classifier<S>, S, &mut Arith),
) {
    let mut winner_iter = winners.iter().peekable();
    let mut unsettled = 0;
    for &index in matched {
        let at = index as usize;
        // Match-set members often follow one another: no call for no run.
        if unsettled < at {
            life_tax(&mut population[unsettled..at], rates, arith);
        }
        unsettled = at + 1;
        let classifier = &mut population[at];
        let b = bid_at(classifier.strength, bid_rates[at], arith);
        if winner_iter.next_if(|&&w| w == index).is_some() {
            winner(classifier, b, arith);
        } else {
            let tax = b.portion(rates.bid_tax, arith);
            classifier.strength = classifier.strength.sub(tax, arith);
        }
    }
    life_tax(&mut population[unsettled..], rates, arith);
}

/// Eq. 3 for classifiers that matched nothing: `S <- S - Tax_life * S`.
fn life_tax<S: Strength>(classifiers: &mut [Classifier<S>], rates: &Rates<S>, arith: &mut Arith) {
    if rates.life_tax == S::ZERO {
        return;
    }
    for classifier in classifiers {
        classifier.strength = classifier.strength.taxed(rates.life_tax, arith);
    }
}

/// Adds `amount`, split equally, to the classifiers at `indices`.
pub(crate) fn share<S: Strength>(
    population: &mut [Classifier<S>],
    indices: &[u16],
    amount: S,
    arith: &mut Arith,
) {
    if indices.is_empty() {
        return;
    }
    let each = amount.div_count(indices.len() as u32);
    for &index in indices {
        if let Some(classifier) = population.get_mut(index as usize) {
            classifier.strength = classifier.strength.add(each, arith);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::auction::bid_rate;
    use crate::classifier::Shape;
    use crate::params::Params;
    use fixed::types::I16F16;

    fn rule<S: Strength>(condition: &str, strength: f32) -> Classifier<S> {
        Classifier::parse(&format!("{condition} : 1"), S::from_f32(strength)).unwrap()
    }

    /// The bid rates of `population`, for a one-condition shape of `bits`.
    fn rates_of<S: Strength>(population: &[Classifier<S>], bits: u8, rates: &Rates<S>) -> Vec<S> {
        let shape = Shape::new(bits, 1).unwrap();
        let mut arith = Arith::default();
        population
            .iter()
            .map(|c| bid_rate(c, shape, rates, &mut arith))
            .collect()
    }

    fn rates<S: Strength>(discount: f32) -> Rates<S> {
        Rates::from_params(&Params {
            bid_coefficient: 0.1,
            specificity_weight: 1.0,
            bid_tax: 0.05,
            life_tax: 0.01,
            discount,
            ..Params::default()
        })
    }

    /// Hand-worked step: rules 0 (winner), 1 (matched loser), 2 (unmatched), 3 (previous winner).
    fn hand_worked<S: Strength>() {
        let mut population = [
            rule::<S>("10", 100.0),
            rule("1#", 50.0),
            rule("01", 40.0),
            rule("11", 20.0),
        ];
        let mut arith = Arith::default();
        let rates = rates(1.0);
        let bid_rates = rates_of(&population, 2, &rates);
        settle(
            (&mut population, &bid_rates),
            &[0, 1],
            &[0],
            &[3],
            &rates,
            &mut arith,
        );
        let s: [f32; 4] = core::array::from_fn(|i| population[i].strength.to_f32());
        // eq. 2: winner's bid 0.1*100*1 = 10 -> 90.
        assert!((s[0] - 90.0).abs() < 1e-3, "{s:?}");
        // eq. 4: loser's bid 0.1*50*0.5 = 2.5, tax 0.05*2.5 = 0.125 -> 49.875.
        assert!((s[1] - 49.875).abs() < 1e-3, "{s:?}");
        // eq. 3: 40 * (1 - 0.01) = 39.6.
        assert!((s[2] - 39.6).abs() < 1e-3, "{s:?}");
        // Bucket brigade: 20 + 10 = 30; it did not match, so it also paid life tax 0.2.
        assert!((s[3] - 29.8).abs() < 1e-3, "{s:?}");
        // eq. 2's reward arrives afterwards: 90 + 5 = 95.
        share(&mut population, &[0], S::from_f32(5.0), &mut arith);
        assert!((population[0].strength.to_f32() - 95.0).abs() < 1e-3);
        assert_eq!(arith, Arith::default());
    }

    #[test]
    fn eqs_2_to_4_by_hand_fixed() {
        hand_worked::<I16F16>();
    }

    #[test]
    fn eqs_2_to_4_by_hand_float() {
        hand_worked::<f32>();
        hand_worked::<f64>();
    }

    #[test]
    fn eq5_is_the_sum_of_the_parts() {
        // For a matched loser eq. 5 reads S(t+1) = S(t) + R - Tax_bid * B with Tax_life = 0.
        let mut population = [rule::<f64>("1", 10.0), rule("1", 30.0)];
        let mut arith = Arith::default();
        let rates = rates(1.0);
        let bid_rates = rates_of(&population, 1, &rates);
        settle(
            (&mut population, &bid_rates),
            &[0, 1],
            &[1],
            &[],
            &rates,
            &mut arith,
        );
        let b = 0.1 * 10.0;
        assert!((population[0].strength - (10.0 - 0.05 * b)).abs() < 1e-6);
    }

    #[test]
    fn discount_shrinks_the_brigade_payment() {
        let mut population = [rule::<f32>("1", 100.0), rule("0", 0.0)];
        let mut arith = Arith::default();
        let rates = Rates {
            life_tax: 0.0,
            ..rates(0.5)
        };
        let bid_rates = rates_of(&population, 1, &rates);
        settle(
            (&mut population, &bid_rates),
            &[0],
            &[0],
            &[1],
            &rates,
            &mut arith,
        );
        assert!((population[1].strength - 5.0).abs() < 1e-4);
    }

    /// The same step settled with an income of 20: the winner pays its bid
    /// on 100 (10) and keeps the rest; its suppliers are owed the bid (paid
    /// out of the income). With an income of 4, they are owed only the 4.
    fn after_income<S: Strength>() {
        let mut population = [rule::<S>("10", 100.0), rule("1#", 50.0), rule("01", 40.0)];
        let mut arith = Arith::default();
        let mut owed = None;
        let unit = rates(1.0);
        let bid_rates = rates_of(&population, 2, &unit);
        settle_after_income(
            (&mut population, &bid_rates),
            (&[0, 1], &[0]),
            S::from_f32(20.0),
            &unit,
            &mut arith,
            |index, amount, _| owed = Some((index, amount.to_f32())),
        );
        let s: [f32; 3] = core::array::from_fn(|i| population[i].strength.to_f32());
        // eq. 2: 100 - 10 + 20.
        assert!((s[0] - 110.0).abs() < 1e-3, "{s:?}");
        let (index, amount) = owed.unwrap();
        assert_eq!(index, 0);
        assert!((amount - 10.0).abs() < 1e-3);
        assert!((s[1] - 49.875).abs() < 1e-3, "{s:?}");
        assert!((s[2] - 39.6).abs() < 1e-3, "{s:?}");
        let mut poor = [rule::<S>("1", 100.0)];
        let half = rates(0.5);
        let bid_rates = rates_of(&poor, 1, &half);
        settle_after_income(
            (&mut poor, &bid_rates),
            (&[0], &[0]),
            S::from_f32(4.0),
            &half,
            &mut arith,
            |_, amount, _| assert!((amount.to_f32() - 2.0).abs() < 1e-3),
        );
        // A penalty passes nothing on.
        let mut penalised = [rule::<S>("1", 5.0)];
        let bid_rates = rates_of(&penalised, 1, &unit);
        settle_after_income(
            (&mut penalised, &bid_rates),
            (&[0], &[0]),
            S::from_f32(-20.0),
            &unit,
            &mut arith,
            |_, amount, _| assert_eq!(amount, S::ZERO),
        );
        assert!((penalised[0].strength.to_f32() + 15.5).abs() < 1e-3);
    }

    #[test]
    fn settlement_after_income_by_hand() {
        after_income::<I16F16>();
        after_income::<f32>();
        after_income::<f64>();
    }

    #[test]
    fn saturated_rewards_are_counted_not_wrapped() {
        let mut population = [rule::<I16F16>("1", 32_000.0)];
        let mut arith = Arith::default();
        share(
            &mut population,
            &[0],
            I16F16::from_f32(10_000.0),
            &mut arith,
        );
        assert_eq!(population[0].strength, I16F16::MAX);
        assert_eq!(arith.saturations, 1);
    }
}
