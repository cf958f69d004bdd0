//! Board specifics for QEMU `mps2-an386`: console output and exit through
//! semihosting (run QEMU with `-semihosting-config enable=on,target=native`),
//! UART0 ([`Uart0`], the serial link's port) and SysTick cycle measurement
//! ([`Ticks`]). Everything that touches the machine rather than the controller
//! lives here.
//!
//! The console (QEMU's stdout) carries one format per build, never both:
//! text lines in the report builds (features `self-test`, `measure`,
//! `uart-echo`), which scripts read, and defmt frames in the link build
//! (`defmt-semihosting`), which `host_sim::target_log` decodes with the ELF.
//! [`log`] and [`panic`] write whichever this build uses.

mod ticks;
mod uart;

use core::fmt;
use core::panic::PanicInfo;
use core::sync::atomic::{AtomicBool, Ordering};
use cortex_m_semihosting::{debug, hprintln};
// The defmt global logger: frames go to the semihosting console.
use defmt_semihosting as _;

#[allow(unused_imports, reason = "the host scripts convert for now")]
pub use ticks::ticks_to_instructions;
pub use ticks::Ticks;
pub use uart::Uart0;

/// The board's peripherals the firmware uses, each with one owner.
pub struct Board {
    /// UART0, set up for 115200 baud, polled.
    pub uart: Uart0,
    /// SysTick, free-running for cycle measurement.
    pub ticks: Ticks,
}

impl Board {
    /// Sets up UART0 and SysTick; `None` on a second call (it takes the core
    /// peripherals through [`cortex_m::Peripherals::take`]).
    pub fn take() -> Option<Self> {
        let core = cortex_m::Peripherals::take()?;
        Some(Board {
            uart: Uart0::new(),
            ticks: Ticks::new(core.SYST),
        })
    }
}

/// Whether this build's console is text; otherwise it is defmt frames, and
/// the firmware logs with `defmt`'s macros.
pub const TEXT_CONSOLE: bool = cfg!(any(feature = "self-test", feature = "uart-echo"));

/// Prints one line on the host's console: a text line, or in the link build
/// an `info` defmt frame (formatted on the target; prefer `defmt::info!`).
pub fn log(args: fmt::Arguments) {
    if TEXT_CONSOLE {
        hprintln!("{}", args);
    } else {
        defmt::info!("{}", defmt::Display2Format(&args));
    }
}

/// Reports a panic on the console (an `error` frame in the link build) and
/// ends the run with failure. A panic while reporting one (say, inside the
/// logger) exits without a word.
pub fn panic(info: &PanicInfo) -> ! {
    static PANICKING: AtomicBool = AtomicBool::new(false);
    // Load and store, not swap: thumbv6m has no atomic read-modify-write.
    if !PANICKING.load(Ordering::Relaxed) {
        PANICKING.store(true, Ordering::Relaxed);
        if TEXT_CONSOLE {
            hprintln!("panic: {}", info);
        } else {
            // On one line: `PanicInfo`'s Display puts the message on a second.
            let message = info.message();
            match info.location() {
                Some(at) => defmt::error!("panic at {}: {}", at, defmt::Display2Format(&message)),
                None => defmt::error!("panic: {}", defmt::Display2Format(&message)),
            }
        }
    }
    exit(false)
}

/// Ends the QEMU run with exit status 0 (`success`) or 1.
pub fn exit(success: bool) -> ! {
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Without a semihosting host, `exit` returns: park the core.
    loop {
        cortex_m::asm::wfi();
    }
}
