//! The text console: lines, read by the host as they are.

use core::fmt;
use core::panic::PanicInfo;
use cortex_m_rt::ExceptionFrame;

/// Prints one line on the host's console.
pub fn log(args: fmt::Arguments) {
    super::line(args);
}

/// Reports a panic (`panic: ...`) and ends the run with failure.
pub fn panic(info: &PanicInfo) -> ! {
    if super::first_panic() {
        log(format_args!("panic: {info}"));
    }
    super::exit(false)
}

/// Reports a HardFault (`hard fault: pc ..., lr ..., xpsr ...`, the stacked
/// registers of the faulting code) and ends the run with failure.
pub fn hard_fault(frame: &ExceptionFrame) -> ! {
    log(format_args!(
        "hard fault: pc {:#010x}, lr {:#010x}, xpsr {:#010x}",
        frame.pc(),
        frame.lr(),
        frame.xpsr()
    ));
    super::exit(false)
}
