//! The text console: lines over semihosting, read by the host as they are.

use core::fmt;
use core::panic::PanicInfo;
use cortex_m_rt::ExceptionFrame;
use cortex_m_semihosting::hprintln;

/// Prints one line on the host's console.
pub fn log(args: fmt::Arguments) {
    hprintln!("{}", args);
}

/// Reports a panic (`panic: ...`) and ends the run with failure.
pub fn panic(info: &PanicInfo) -> ! {
    if super::first_panic() {
        hprintln!("panic: {}", info);
    }
    super::exit(false)
}

/// Reports a HardFault (`hard fault: pc ..., lr ..., xpsr ...`, the stacked
/// registers of the faulting code) and ends the run with failure.
pub fn hard_fault(frame: &ExceptionFrame) -> ! {
    hprintln!(
        "hard fault: pc {:#010x}, lr {:#010x}, xpsr {:#010x}",
        frame.pc(),
        frame.lr(),
        frame.xpsr()
    );
    super::exit(false)
}
