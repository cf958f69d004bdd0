//! Firmware for the learning-classifier controller on a Cortex-M (QEMU
//! `mps2-an386` and `microbit`, and the real BBC micro:bit
//! v2): the library the programs in `src/bin/` share. Each program is its own ELF:
//! - `link`: the device end of the serial link, the robot hierarchy
//!   (5 x 32 classifiers) in static memory answering the host's frames on
//!   UART0 (`lcs_nostd::protocol::Device`), logging with defmt;
//! - `self-test`: one 64-classifier system learns to copy the first bit of a
//!   16-bit percept, then reports its exploit accuracy and a checksum of its
//!   rule base ([`self_test`]), so host and target runs can be compared;
//! - `measure`: the self-test, then SysTick timings of that system's steps
//!   and of cycles of the robot hierarchy ([`measure`], `cargo xtask measure`);
//! - `uart-echo`: echoes UART0 until byte 0x04 (`cargo xtask uart-echo-check`);
//! - `fault`: reads an invalid address, so the HardFault handler reports it
//!   and ends the run with failure (`cargo xtask fault-check`);
//! - `storage-check`: saves a small device's rules to the board's flash
//!   ([`flash`]), loads them back, wraps the region, reboots the store and
//!   cuts the power at every step of a save (`cargo xtask storage-check`).
//!
//! Run one under QEMU with `cargo xtask run <program>`, or on a micro:bit v2
//! with `cargo xtask flash <program>` (probe-rs; README, "The thumb target").
//!
//! **Board**: one module per board in `src/boards/`, chosen by the one
//! `board-*` feature in the block below ([`board`]); `build.rs` picks its
//! memory layout, `memory-<board>.x`. A board module provides
//! `CORE_CLOCK_HZ`, `UNMAPPED`, and `Board::take()`, which
//! sets up the one [`Board`] every board shares (its `ticks`,
//! [`ticks::Ticks`], and, if the board has the link's UART, feature
//! `link-uart`, its `uart` of the board's type `Uart`: `embedded-io`, plus
//! `take_rx_overrun`); it re-exports `Board`. It records its QEMU machine, or for real hardware its
//! probe-rs chip, and its clock in the ELF with [`board_note!`]. Another
//! board is a new file, a memory layout and a feature.
//!
//! **Console**: one format per program ([`console`]), text lines or defmt
//! frames, over semihosting on the QEMU boards and RTT on real hardware (the
//! board feature picks it). Every program registers the panic and HardFault
//! handlers of its format, so a fault is reported and ends the run instead
//! of hanging.

#![no_std]

pub mod console;
pub mod flash;

// For `console_handlers!`, expanded in the programs.
#[doc(hidden)]
pub use cortex_m_rt::{exception, ExceptionFrame};

pub mod measure;
pub mod self_test;
pub mod stack;
pub mod ticks;

#[cfg(any(
    all(feature = "board-mps2-an386", feature = "board-microbit"),
    all(feature = "board-mps2-an386", feature = "board-microbit-v2"),
    all(feature = "board-microbit", feature = "board-microbit-v2"),
))]
compile_error!(
    "the board features exclude each other: enable exactly one (board-mps2-an386 is the \
     default; use --no-default-features for board-microbit or board-microbit-v2)"
);

mod boards {
    #[cfg(any(feature = "board-mps2-an386", feature = "board-microbit"))]
    pub(crate) mod polled;
    pub(crate) mod registers;

    cfg_if::cfg_if! {
        if #[cfg(feature = "board-mps2-an386")] {
            pub mod mps2_an386;
            pub use mps2_an386 as board;
        } else if #[cfg(feature = "board-microbit")] {
            pub mod microbit;
            pub use microbit as board;
        } else if #[cfg(feature = "board-microbit-v2")] {
            pub mod microbit_v2;
            pub use microbit_v2 as board;
        } else {
            compile_error!(
                "enable exactly one board feature: board-mps2-an386 (the default) \
                 or, with --no-default-features, board-microbit or board-microbit-v2"
            );
        }
    }

    /// The board's peripherals the firmware uses, each with one owner: what
    /// the board module's `Board::take` sets up (`board::Board` too).
    pub struct Board {
        /// The link's UART (a board with the feature `link-uart`).
        #[cfg(feature = "link-uart")]
        pub uart: board::Uart,
        /// SysTick, free-running for cycle measurement.
        pub ticks: crate::ticks::Ticks,
    }
}
/// The board this build is for (see the crate docs).
pub use boards::board;
pub use boards::Board;

#[cfg(any(
    all(feature = "f32", feature = "f64"),
    all(feature = "f32", feature = "i20f12"),
    all(feature = "f64", feature = "i20f12"),
))]
compile_error!("the numeric features f32, f64 and i20f12 exclude each other: enable at most one");

/// The numeric type of the controller: `I16F16` fixed point unless one of the
/// features `f32`, `f64` or `i20f12` picks another.
#[cfg(not(any(feature = "f32", feature = "f64", feature = "i20f12")))]
pub type Number = lcs_nostd::I16F16;
/// The numeric type of the controller (feature `f32`).
#[cfg(feature = "f32")]
pub type Number = f32;
/// The numeric type of the controller (feature `f64`).
#[cfg(feature = "f64")]
pub type Number = f64;
/// The numeric type of the controller (feature `i20f12`).
#[cfg(feature = "i20f12")]
pub type Number = lcs_nostd::I20F12;

/// Classifiers of the self-test's system (the link program's hierarchy has
/// the robot's, `lcs_nostd::robot::CAPACITIES`).
pub const CLASSIFIERS: usize = 64;

/// Records the board in the ELF for the host, at no cost in flash or RAM: a
/// section `.firmware_board` that is not loaded, holding
/// `qemu-machine=<machine> core-clock-hz=<hz>` for a board that QEMU
/// emulates (`board_note!("<machine>", hz)`), or
/// `board=<board> probe-rs-chip=<chip> core-clock-hz=<hz>` for real hardware
/// (`board_note!(board = "<board>", probe_rs_chip = "<chip>", hz)`, the
/// board as its feature names it). `cargo xtask qemu` boots the ELF on that
/// QEMU machine, or refuses a hardware board's with how to run it there
/// (`cargo xtask flash`, which gives probe-rs that chip), and `cargo xtask
/// measure` turns SysTick ticks into time with that clock. `build.rs` makes
/// the linker keep it in every program (`--undefined=__firmware_board_note`),
/// even one that uses nothing else from the board module.
#[macro_export]
macro_rules! board_note {
    (board = $board:literal, probe_rs_chip = $chip:literal, $core_clock_hz:expr) => {
        $crate::board_note!(@note "board=", $board, " probe-rs-chip=", $chip; $core_clock_hz);
    };
    ($machine:literal, $core_clock_hz:expr) => {
        $crate::board_note!(@note "qemu-machine=", $machine; $core_clock_hz);
    };
    (@note $($text:literal),+; $core_clock_hz:expr) => {
        core::arch::global_asm!(
            ".pushsection .firmware_board,\"\",%progbits",
            ".globl __firmware_board_note",
            "__firmware_board_note:",
            concat!(".ascii \"", $($text,)+ " core-clock-hz={hz}\\n\""),
            ".popsection",
            hz = const $core_clock_hz,
        );
    };
}
