//! The console and the end of a run. Its transport is the board's, chosen
//! here and nowhere else, by the feature the board feature sets:
//!
//! - `console-semihosting` (the QEMU boards): semihosting, QEMU's stdout (run
//!   QEMU with `-semihosting-config enable=on,target=native`); the end of a
//!   run ends QEMU with the program's status.
//! - `console-rtt` (real hardware, the micro:bit v2): RTT through the debug
//!   probe (`defmt-rtt`), which `probe-rs run` reads and decodes with the
//!   ELF; panics are reported by `panic-probe` (`print-defmt`). The end of a
//!   run is a semihosting exit while a debugger is attached (`probe-rs run`
//!   then exits with the program's status), otherwise the core parks: a
//!   semihosting call with no debugger would fault.
//!
//! A program's console carries one format, never both: text lines
//! ([`text`]: self-test, measure, uart-echo, fault), which the host reads as
//! they are (over RTT they travel as defmt's `println!`, formatted on the
//! target), or defmt frames ([`defmt`]: the link program), which the host
//! decodes with the ELF's table (`cargo xtask qemu`, `host_sim::target_log`,
//! `probe-rs run`). Each program registers the panic and HardFault handlers
//! of its format with one line, `firmware_stub::console_handlers!(text);` or
//! `(defmt)`.
//!
//! Both report on the console and end the run with failure: under QEMU the
//! emulator exits with status 1 at once, instead of the core spinning until
//! a script's timeout. (Over RTT, `panic-probe` reports a panic and ends it
//! with `udf`, so the HardFault report of that `udf` follows.)

pub mod defmt;
pub mod text;

use core::sync::atomic::{AtomicBool, Ordering};

cfg_if::cfg_if! {
    if #[cfg(feature = "console-rtt")] {
        mod rtt;
        use rtt as transport;
    } else if #[cfg(feature = "console-semihosting")] {
        mod semihosting;
        use semihosting as transport;
    } else {
        compile_error!("the board feature sets the console: console-semihosting or console-rtt");
    }
}

/// Ends the run with status 0 (`success`) or 1: QEMU exits with it, and so
/// does `probe-rs run` on a real board.
pub use transport::exit;
/// One text line on the console ([`text::log`]).
use transport::line;

/// Registers the panic and HardFault handlers of console `text` or
/// `defmt` in a program: both report on that console and fail the run.
/// (On the RTT console the panic handler is `panic-probe`'s, already linked
/// by this library.)
#[macro_export]
macro_rules! console_handlers {
    ($format:ident) => {
        #[$crate::exception]
        unsafe fn HardFault(frame: &$crate::ExceptionFrame) -> ! {
            $crate::console::$format::hard_fault(frame)
        }

        $crate::__console_panic_handler!($format);
    };
}

/// Whether this is the first panic: a panic while reporting one (say,
/// inside the logger) exits without a word.
fn first_panic() -> bool {
    static PANICKING: AtomicBool = AtomicBool::new(false);
    // Load and store, not swap: thumbv6m has no atomic read-modify-write.
    let first = !PANICKING.load(Ordering::Relaxed);
    PANICKING.store(true, Ordering::Relaxed);
    first
}

/// Tells the semihosting host (QEMU, or a debugger such as `probe-rs run`)
/// that the program ended, with status 0 (`success`) or 1. Returns if the
/// host lets the program go on.
fn semihosting_exit(success: bool) {
    use cortex_m_semihosting::debug;
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
}

/// Parks the core for good.
fn park() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
