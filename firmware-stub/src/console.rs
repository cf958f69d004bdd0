//! The console, QEMU's stdout through semihosting (run QEMU with
//! `-semihosting-config enable=on,target=native`), and the end of a run.
//!
//! A program's console carries one format, never both: text lines
//! ([`text`]: self-test, measure, uart-echo, fault), which the host reads as
//! they are, or defmt frames ([`defmt`]: the link program, through
//! `defmt-semihosting`), which the host decodes with the ELF's table
//! (`cargo xtask qemu`, `host_sim::target_log`). Each program registers the
//! panic and HardFault handlers of its format with one line,
//! `firmware_stub::console_handlers!(text);` or `(defmt)`.
//!
//! Both report on the console and end the run with failure: under QEMU the
//! emulator exits with status 1 at once, instead of the core spinning until
//! a script's timeout.

pub mod defmt;
pub mod text;

/// Registers the panic and HardFault handlers of console `text` or
/// `defmt` in a program: both report on that console and fail the run.
#[macro_export]
macro_rules! console_handlers {
    ($format:ident) => {
        #[$crate::exception]
        unsafe fn HardFault(frame: &$crate::ExceptionFrame) -> ! {
            $crate::console::$format::hard_fault(frame)
        }

        #[panic_handler]
        fn panic(info: &core::panic::PanicInfo) -> ! {
            $crate::console::$format::panic(info)
        }
    };
}

use core::sync::atomic::{AtomicBool, Ordering};
use cortex_m_semihosting::debug;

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

/// Whether this is the first panic: a panic while reporting one (say,
/// inside the logger) exits without a word.
fn first_panic() -> bool {
    static PANICKING: AtomicBool = AtomicBool::new(false);
    // Load and store, not swap: thumbv6m has no atomic read-modify-write.
    let first = !PANICKING.load(Ordering::Relaxed);
    PANICKING.store(true, Ordering::Relaxed);
    first
}
