//! Wilson's XCS (`lcs_nostd::xcs`) learning the 6-multiplexer on the
//! target: `lcs_nostd::xcs::multiplexer::run`, explore and exploit trials
//! alternating, reward 1000 for the right answer, at most 400
//! micro-classifiers (`XcsParams::DEFAULT`) in the board's [`SLOTS`]
//! macro-classifier slots (`board::XCS_SLOTS`: 400 on the M4F board, 64 on
//! the micro:bit, whose 16 KiB hold no more beside the self-test system, the
//! robot hierarchy and the stack; with its slots full the learner deletes),
//! learner and inputs seeded by [`SEED`]. Exploit trials update nothing
//! (`XcsParams::exploit_updates` off, `XcsParams::DEFAULT`'s) and never
//! run the GA. It prints the timings of explore trials (`xcs-learn`:
//! decide, reward, and the GA when it runs) and exploit trials
//! (`xcs-exploit`: decide and reward), and a line with the slots, saying
//! when the last 1000 exploit answers first held 99% right ones (0:
//! never), how many of the last 1000 were right, and CRC-32s of the
//! actions taken and of the final population, which
//! `tests/tests/xcs_target.rs` checks against the host's run with as many
//! slots. The QEMU boards only (`mps2-an386` and
//! `microbit`), not the micro:bit v2.
//!
//! Measured (I16F16, mean instructions, `cargo xtask measure`; the budget
//! `xtask/cycle-budget.toml` holds them): on the M4F, 400 slots, 10,192 an
//! explore trial and 2,653 an exploit trial, 99% at pair 2,125; on the M0,
//! 64 slots, 21,528 and 4,270, 99% at pair 4,259. Issue 25's M4F targets,
//! at most 20,000 and 8,000, are met (docs/target.md, "XCS learning on the
//! M4F and the M0").

use super::Summary;
use crate::board;
use crate::console::{self, text::log};
use crate::ticks::Ticks;
use lcs_nostd::xcs::{multiplexer, Xcs, XcsParams, XcsSlot};
use static_cell::ConstStaticCell;

/// Macro-classifier slots of the learner: the board's
/// (`board::XCS_SLOTS`).
pub const SLOTS: usize = board::XCS_SLOTS;
/// Explore and exploit pairs run.
pub const PAIRS: u32 = 5000;
/// The seed of the learner and of its inputs.
pub const SEED: u64 = 1;

/// Builds the learner with the board's [`SLOTS`] in place in a static
/// (never on the stack: on the micro:bit a copy of it would not fit) and
/// runs [`time_run`] on it. Exits with failure if the learner refuses its
/// configuration.
pub fn report_xcs(ticks: &mut Ticks) {
    static XCS: ConstStaticCell<XcsSlot<crate::Number, SLOTS>> =
        ConstStaticCell::new(XcsSlot::new());
    let Ok(learner) = XCS
        .take()
        .start(XcsParams::DEFAULT, multiplexer::BITS, 2, SEED)
    else {
        log(format_args!("bad xcs configuration"));
        console::exit(false)
    };
    time_run(learner, ticks);
}

/// Trains `xcs`, of any slot count `N`, on the 6-multiplexer for [`PAIRS`]
/// pairs ([`multiplexer::run`], the loop a host test repeats), timing every
/// trial, and prints the figures (see the module docs). Exits with failure
/// if a trial fails.
pub fn time_run<const N: usize>(xcs: &mut Xcs<crate::Number, N>, ticks: &mut Ticks) {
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
