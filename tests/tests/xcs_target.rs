//! XCS learns on the target as on the host: the measure program's
//! 6-multiplexer run (`firmware-stub/src/measure/xcs.rs`, under QEMU)
//! takes every action the host's takes and ends with the same population,
//! for I16F16 and f32, on the Cortex-M4F (`mps2-an386`, 400 slots) and on
//! the Cortex-M0 (QEMU's micro:bit, 64 slots), each against the host's run
//! with the same slot count. Run by `scripts/test-all` (it builds the
//! firmware).

use lcs_nostd::xcs::{multiplexer, Xcs, XcsParams};
use lcs_nostd::{Strength, I16F16};
use target_link::cost::{run_measure, MeasureRun};
use target_link::firmware::{figures_board, M0, M4F};
use target_link::toolchain::Toolchain;
use target_link::Numeric;

/// The M4F board's learner: 400 slots, as `XCS_SLOTS` in
/// `firmware-stub/src/boards/mps2_an386.rs` (the line says it).
const M4F_SLOTS: usize = 400;
/// The micro:bit's: 64 slots, as `XCS_SLOTS` in
/// `firmware-stub/src/boards/microbit.rs`.
const M0_SLOTS: usize = 64;

/// The line the firmware prints for a run of `pairs` pairs from `seed`
/// with `N` slots, computed here.
fn on_the_host<S: Strength, const N: usize>(pairs: u32, seed: u64) -> String {
    let mut xcs: Box<Xcs<S, N>> =
        Box::new(Xcs::new(XcsParams::DEFAULT, multiplexer::BITS, 2, seed).unwrap());
    let run = multiplexer::run(&mut xcs, pairs, seed, |_, trial| trial()).unwrap();
    format!("xcs 6-multiplexer: {run}")
}

/// The number before `word` in `line` (`5000` for `pairs` in `"5000 pairs"`).
fn before(line: &str, word: &str) -> u64 {
    let words: Vec<&str> = line.split([' ', ',']).filter(|w| !w.is_empty()).collect();
    let at = words.iter().position(|&w| w == word).unwrap();
    words[at - 1].parse().unwrap()
}

/// Runs the measure program for `target` on its figures board, for I16F16
/// and f32, and checks its XCS line against the host's run with `N` slots.
fn the_target_takes_every_action_the_host_takes<const N: usize>(target: &'static str) {
    let toolchain = Toolchain::detect().unwrap();
    for numeric in [Numeric::I16f16, Numeric::F32] {
        let run = MeasureRun {
            target,
            numeric,
            board: figures_board(target, numeric),
        };
        let (measured, status) = run_measure(&toolchain, run, None).unwrap();
        assert!(status.success(), "{target} {numeric:?}: {status}");
        let line = measured
            .readings
            .other
            .iter()
            .find(|l| l.starts_with("xcs 6-multiplexer"))
            .unwrap_or_else(|| {
                panic!(
                    "{target} {numeric:?}: no xcs line in {:?}",
                    measured.readings.other
                )
            });
        let (slots, pairs, seed) = (
            before(line, "slots") as usize,
            before(line, "pairs") as u32,
            line.split("seed ").nth(1).unwrap(),
        );
        let seed: u64 = seed.split(',').next().unwrap().parse().unwrap();
        assert_eq!(slots, N, "{target} {numeric:?}: the board's slots: {line}");
        assert!(pairs >= 2500, "at least 5,000 steps: {line}");
        let host = match numeric {
            Numeric::I16f16 => on_the_host::<I16F16, N>(pairs, seed),
            _ => on_the_host::<f32, N>(pairs, seed),
        };
        assert_eq!(line, &host, "{target} {numeric:?}");
        // And it learned (the host's figure is the target's): on the M4F
        // 99% of the last 1000 answers right at some pair; on the M0, whose
        // 64 slots make f32 end at 979 of the last 1000 without ever
        // holding 99%, at least 950, where a learner that stopped learning
        // gets about 500.
        if target == M4F {
            assert!(!line.contains("99% at pair 0,"), "{line}");
        }
        let right: u32 = line
            .split("right ")
            .nth(1)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(right >= 950, "{target} {numeric:?}: {line}");
    }
}

#[test]
#[ignore = "builds the measure program and runs it under QEMU (scripts/test-all runs it)"]
fn xcs_on_the_m4f_takes_every_action_the_host_takes() {
    the_target_takes_every_action_the_host_takes::<M4F_SLOTS>(M4F);
}

#[test]
#[ignore = "builds the measure program and runs it under QEMU (scripts/test-all runs it)"]
fn xcs_on_the_m0_takes_every_action_the_host_takes() {
    the_target_takes_every_action_the_host_takes::<M0_SLOTS>(M0);
}
