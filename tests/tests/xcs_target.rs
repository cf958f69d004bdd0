//! XCS learns on the Cortex-M4F as on the host: the measure program's
//! 6-multiplexer run (`firmware-stub/src/measure/xcs.rs`, under QEMU)
//! takes every action the host's takes and ends with the same population,
//! for I16F16 and f32. Run by `scripts/test-all` (it builds the firmware).

use lcs_nostd::xcs::{multiplexer, Xcs, XcsParams};
use lcs_nostd::{Strength, I16F16};
use target_link::cost::{run_measure, MeasureRun};
use target_link::firmware::{figures_board, M4F};
use target_link::toolchain::Toolchain;
use target_link::Numeric;

/// The firmware's learner: 400 slots, as `SLOTS` there (the line says it).
const SLOTS: usize = 400;

/// The line the firmware prints for a run of `pairs` pairs from `seed`,
/// computed here.
fn on_the_host<S: Strength>(pairs: u32, seed: u64) -> String {
    let mut xcs: Box<Xcs<S, SLOTS>> =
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

#[test]
#[ignore = "builds the measure program and runs it under QEMU (scripts/test-all runs it)"]
fn xcs_on_the_m4f_takes_every_action_the_host_takes() {
    let toolchain = Toolchain::detect().unwrap();
    for numeric in [Numeric::I16f16, Numeric::F32] {
        let run = MeasureRun {
            target: M4F,
            numeric,
            board: figures_board(M4F, numeric),
        };
        let (measured, status) = run_measure(&toolchain, run, None).unwrap();
        assert!(status.success(), "{numeric:?}: {status}");
        let line = measured
            .readings
            .other
            .iter()
            .find(|l| l.starts_with("xcs 6-multiplexer"))
            .unwrap_or_else(|| panic!("{numeric:?}: no xcs line in {:?}", measured.readings.other));
        let (pairs, seed) = (
            before(line, "pairs") as u32,
            line.split("seed ").nth(1).unwrap(),
        );
        let seed: u64 = seed.split(',').next().unwrap().parse().unwrap();
        assert!(pairs >= 2500, "at least 5,000 steps: {line}");
        let host = match numeric {
            Numeric::I16f16 => on_the_host::<I16F16>(pairs, seed),
            _ => on_the_host::<f32>(pairs, seed),
        };
        assert_eq!(line, &host, "{numeric:?}");
        // And it learned: the host's figure is the target's.
        assert!(!line.contains("99% at pair 0,"), "{line}");
    }
}
