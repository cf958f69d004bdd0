//! The measure program: the self-test, then SysTick timings of the trained
//! system's steps and of cycles of the robot hierarchy, printed as
//! `measure NAME TICKS` lines (`firmware_stub::measure`). Run it with
//! `cargo xtask measure`, which boots it under QEMU with `-icount` and turns
//! ticks into instructions.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use firmware_stub::board::Board;
use firmware_stub::console::{self, text};
use firmware_stub::measure;
use firmware_stub::self_test::{self, SelfTest};

#[entry]
fn main() -> ! {
    firmware_stub::stack::paint();
    let Some(mut board) = Board::take() else {
        console::exit(false)
    };
    let mut test = SelfTest::run();
    let SelfTest { lcs, env, .. } = &mut test;
    measure::report(
        lcs,
        &mut || self_test::percept(env),
        self_test::reward(),
        &mut board.ticks,
    );
    measure::report_hierarchy(&mut board.ticks);
    #[cfg(any(feature = "board-mps2-an386", feature = "board-microbit"))]
    measure::report_xcs(&mut board.ticks);
    #[cfg(all(
        feature = "board-mps2-an386",
        not(any(feature = "f32", feature = "f64", feature = "i20f12"))
    ))]
    measure::report_xcs_hierarchy(&mut board.ticks);
    // On the micro:bit the stack is what the self-test system, the
    // hierarchy and XCS leave of 16 KiB.
    let (used, size) = firmware_stub::stack::high_water();
    text::log(format_args!("stack used {used} of {size} bytes"));
    if size - used < firmware_stub::stack::MIN_HEADROOM {
        text::log(format_args!(
            "stack too small: want {} bytes never used",
            firmware_stub::stack::MIN_HEADROOM
        ));
        console::exit(false)
    }
    console::exit(test.passed())
}

firmware_stub::console_handlers!(text);
