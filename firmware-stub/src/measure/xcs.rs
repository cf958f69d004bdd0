//! Wilson's XCS (`lcs_nostd::xcs`) learning the 6-multiplexer on the
//! target: `lcs_nostd::xcs::multiplexer::run`, explore and exploit trials
//! alternating, reward 1000 for the right answer, 400 micro-classifiers in
//! at most [`SLOTS`] macro-classifiers, learner and inputs seeded by
//! [`SEED`]. It prints the timings of explore trials (`xcs-learn`: decide,
//! reward, and the GA when it runs) and exploit trials (`xcs-exploit`:
//! decide), and a line saying when the last 1000 exploit answers first held
//! 99% right ones (0: never), how many of the last 1000 were right, and
//! CRC-32s of the actions taken and of the final population, which
//! `tests/tests/xcs_target.rs` checks against the host's. On the M4F board
//! only: the learner takes about 17 KB, which the micro:bit's 16 KiB do not
//! hold beside the rest.

use super::Summary;
use crate::console::{self, text::log};
use crate::ticks::Ticks;
use lcs_nostd::xcs::{multiplexer, Xcs, XcsParams};
use static_cell::StaticCell;

/// Macro-classifier slots (as many as micro-classifiers, as host-sim sizes it).
pub const SLOTS: usize = 400;
/// Explore and exploit pairs run.
pub const PAIRS: u32 = 5000;
/// The seed of the learner and of its inputs.
pub const SEED: u64 = 1;

/// Trains XCS on the 6-multiplexer for [`PAIRS`] pairs
/// ([`multiplexer::run`], the loop a host test repeats), timing every
/// trial, and prints the figures (see the module docs). Exits with failure
/// if the learner refuses its configuration or an input.
pub fn report_xcs(ticks: &mut Ticks) {
    static XCS: StaticCell<Xcs<crate::Number, SLOTS>> = StaticCell::new();
    let Ok(learner) = Xcs::new(XcsParams::DEFAULT, multiplexer::BITS, 2, SEED) else {
        log(format_args!("bad xcs configuration"));
        console::exit(false)
    };
    let xcs = XCS.init(learner);
    let (mut explore, mut exploit) = (Summary::EMPTY, Summary::EMPTY);
    let run = multiplexer::run(xcs, PAIRS, SEED, |exploring, trial| {
        let spent = ticks.measure(trial);
        if exploring {
            explore.add(spent);
        } else {
            exploit.add(spent);
        }
    });
    let Ok(run) = run else {
        log(format_args!("an xcs trial failed"));
        console::exit(false)
    };
    explore.print("xcs-learn");
    exploit.print("xcs-exploit");
    log(format_args!("xcs 6-multiplexer: {run}"));
}
