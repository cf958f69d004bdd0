//! SysTick timings of the trained self-test system, for the `measure`
//! program: printed as `measure NAME TICKS` lines for `cargo xtask measure`,
//! which turns them into instructions (valid under `-icount shift=6` only).
//!
//! First a calibration, to check the ticks-to-instructions formula on the
//! spot: an empty region, 1000 and 2000 straight-line `nop`s, and
//! `cortex_m::asm::delay(n)` (a `subs`/`bne` loop of n + 1 turns, so
//! 2 * (n + 1) instructions). Then [`STEPS`] exploit steps and [`STEPS`]
//! learning steps (a training-loop turn: explore step, reward if the action
//! was right, end of episode), split by whether the GA ran in the step;
//! each figure is min, mean and max over its steps.
//!
//! Then [`report_hierarchy`] times the real controller, the robot
//! hierarchy, built in place in a static (`lcs_nostd::robot::HierarchySlot`,
//! as the link program builds its device), so that it runs on the
//! micro:bit's 16 KB of RAM too, next to the self-test system. On the QEMU
//! boards [`report_xcs`] then times Wilson's XCS learning the 6-multiplexer,
//! with the board's slot count (`board::XCS_SLOTS`: 400 on the M4F board,
//! 64 on the micro:bit). On the M4F board, with I16F16 strengths,
//! `report_xcs_hierarchy` last times the default command's controller, the
//! hierarchy with XCS at `AVOID` and `FINAL`.

mod hierarchy;
#[cfg(any(feature = "board-mps2-an386", feature = "board-microbit"))]
mod xcs;
// I16F16 only: an f32 learning cycle can outlast SysTick's 2^24 ticks.
#[cfg(all(
    feature = "board-mps2-an386",
    not(any(feature = "f32", feature = "f64", feature = "i20f12"))
))]
mod xcs_hierarchy;

use crate::console::text::log;
use crate::ticks::Ticks;
use lcs_nostd::{ClassifierSystem, Message, Mode, Strength};

pub use hierarchy::report_hierarchy;
#[cfg(any(feature = "board-mps2-an386", feature = "board-microbit"))]
pub use xcs::report_xcs;
#[cfg(all(
    feature = "board-mps2-an386",
    not(any(feature = "f32", feature = "f64", feature = "i20f12"))
))]
pub use xcs_hierarchy::report_xcs_hierarchy;

/// Steps measured of each kind.
pub const STEPS: u32 = 32;

/// Ten copies of an expression, as statements.
macro_rules! ten {
    ($e:expr) => {{
        $e;
        $e;
        $e;
        $e;
        $e;
        $e;
        $e;
        $e;
        $e;
        $e;
    }};
}

/// 1000 `nop` instructions in a row: no loop, so nothing else is executed.
#[inline(always)]
fn nop1000() {
    ten!(ten!(ten!(cortex_m::asm::nop())));
}

/// Min, sum and count of a set of tick readings.
#[derive(Clone, Copy)]
struct Summary {
    min: u32,
    max: u32,
    sum: u64,
    count: u32,
}

impl Summary {
    const EMPTY: Summary = Summary {
        min: u32::MAX,
        max: 0,
        sum: 0,
        count: 0,
    };

    fn add(&mut self, ticks: u32) {
        self.min = self.min.min(ticks);
        self.max = self.max.max(ticks);
        // Each reading is below 2^24: a u64 sum cannot overflow.
        self.sum += u64::from(ticks);
        self.count += 1;
    }

    fn print(&self, name: &str) {
        if self.count == 0 {
            log(format_args!("measure {name}.count 0"));
            return;
        }
        let mean = self.sum / u64::from(self.count);
        log(format_args!("measure {name}.count {}", self.count));
        log(format_args!("measure {name}.min {}", self.min));
        log(format_args!("measure {name}.mean {mean}"));
        log(format_args!("measure {name}.max {}", self.max));
    }
}

fn print(name: &str, ticks: u32) {
    log(format_args!("measure {name} {ticks}"));
}

/// Prints the calibration, then times exploit and learning steps of `lcs`
/// on inputs from `percept`, rewarding a right first bit with `reward` as
/// the self-test's training does. Changes `lcs` (the learning steps learn).
pub fn report<S: Strength, const N: usize>(
    lcs: &mut ClassifierSystem<S, N>,
    percept: &mut impl FnMut() -> Message,
    reward: S,
    ticks: &mut Ticks,
) {
    print("empty", ticks.measure(|| {}));
    print("nop1000", ticks.measure(nop1000));
    print(
        "nop2000",
        ticks.measure(|| {
            nop1000();
            nop1000();
        }),
    );
    print("delay1000", ticks.measure(|| cortex_m::asm::delay(1000)));
    print("delay10000", ticks.measure(|| cortex_m::asm::delay(10_000)));

    let mut exploit = Summary::EMPTY;
    for _ in 0..STEPS {
        let input = percept();
        exploit.add(ticks.measure(|| {
            let _ = lcs.step(&[input], Mode::Exploit);
        }));
    }
    exploit.print("exploit");

    let mut learn = Summary::EMPTY;
    let mut learn_ga = Summary::EMPTY;
    for _ in 0..STEPS {
        let input = percept();
        let ga_runs = lcs.stats().ga_runs;
        let spent = ticks.measure(|| {
            if let Ok(decision) = lcs.step(&[input], Mode::Explore) {
                if decision.action.bit(0) == input.bit(0) {
                    lcs.reward(reward);
                }
            }
            lcs.end_episode();
        });
        if lcs.stats().ga_runs == ga_runs {
            learn.add(spent);
        } else {
            learn_ga.add(spent);
        }
    }
    learn.print("learn");
    learn_ga.print("learn-ga");
}
