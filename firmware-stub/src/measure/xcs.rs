//! Wilson's XCS (`lcs_nostd::xcs`) learning the 6-multiplexer on the target,
//! as `host-sim mux --learner xcs` runs it on the host: explore and exploit
//! trials alternate, reward 1000 for the right answer, 400 micro-classifiers
//! in at most [`SLOTS`] macro-classifiers, seed 1, inputs from a
//! [`Xoshiro128`] seeded 1. It prints the timings of explore trials
//! (`xcs-learn`: decide, reward, and the GA when it runs) and exploit
//! trials (`xcs-exploit`: decide), and a line saying when the last 1000
//! exploit answers first held 99% right ones and how many of the last 1000
//! were right. On the M4F board only: the learner takes about 17 KB, which
//! the micro:bit's 16 KiB do not hold beside the rest.

use super::Summary;
use crate::console::{self, text::log};
use crate::ticks::Ticks;
use lcs_nostd::xcs::{Xcs, XcsParams};
use lcs_nostd::{Message, Strength, Xoshiro128};
use static_cell::StaticCell;

/// Macro-classifier slots (as many as micro-classifiers, as host-sim sizes it).
pub const SLOTS: usize = 400;
/// Explore and exploit pairs run.
pub const PAIRS: u32 = 5000;
/// Exploit answers in the window of the 99% criterion.
const WINDOW: usize = 1000;
/// The 6-multiplexer: two address bits, four data bits.
const BITS: u8 = 6;
const ADDRESS_BITS: u8 = 2;

/// The 6-multiplexer's answer for `input`: the data bit (positions 2-5)
/// that the address bits (positions 0 and 1) name.
fn answer(input: Message) -> u8 {
    let address = (input.bits() & ((1 << ADDRESS_BITS) - 1)) as u8;
    u8::from(input.bit(ADDRESS_BITS + address))
}

/// Trains XCS on the 6-multiplexer for [`PAIRS`] pairs, timing every trial,
/// and prints the figures (see the module docs). Exits with failure if the
/// learner refuses its configuration or an input.
pub fn report_xcs(ticks: &mut Ticks) {
    static XCS: StaticCell<Xcs<crate::Number, SLOTS>> = StaticCell::new();
    let params = XcsParams::DEFAULT;
    let Ok(learner) = Xcs::new(params, BITS, 2, 1) else {
        log(format_args!("bad xcs configuration"));
        console::exit(false)
    };
    let xcs = XCS.init(learner);
    let mut rng = Xoshiro128::from_u64(1);
    let reward = crate::Number::from_f32(1000.0);
    let mut right = [false; WINDOW];
    let (mut explore, mut exploit) = (Summary::EMPTY, Summary::EMPTY);
    let mut to_99 = None;
    let mut failed = false;
    for pair in 1..=PAIRS {
        for exploring in [true, false] {
            let Ok(input) = Message::new(rng.next_word() & 0x3F, BITS) else {
                console::exit(false)
            };
            let mut correct = false;
            let spent = ticks.measure(|| match xcs.decide(input, exploring) {
                Ok(decision) => {
                    correct = decision.action == answer(input);
                    let paid = if correct { reward } else { crate::Number::ZERO };
                    failed |= xcs.reward(paid, true).is_err();
                }
                Err(_) => failed = true,
            });
            if exploring {
                explore.add(spent);
            } else {
                exploit.add(spent);
                right[pair as usize % WINDOW] = correct;
            }
        }
        let held = right.iter().filter(|&&r| r).count();
        if to_99.is_none() && pair as usize >= WINDOW && held * 100 >= WINDOW * 99 {
            to_99 = Some(pair);
        }
    }
    if failed {
        log(format_args!("an xcs trial failed"));
        console::exit(false)
    }
    explore.print("xcs-learn");
    exploit.print("xcs-exploit");
    let held = right.iter().filter(|&&r| r).count();
    match to_99 {
        Some(pair) => log(format_args!(
            "xcs 6-multiplexer: 99% of the last {WINDOW} exploit answers at pair {pair}; last {WINDOW}: {held} right; {} macro-classifiers",
            xcs.classifiers().len()
        )),
        None => log(format_args!(
            "xcs 6-multiplexer: 99% never reached in {PAIRS} pairs; last {WINDOW}: {held} right"
        )),
    }
}
