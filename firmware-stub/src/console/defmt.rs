//! The defmt console: `defmt` frames through the board's transport (the
//! global logger: `defmt-semihosting` on QEMU, `defmt-rtt` on real
//! hardware), decoded on the host with the ELF's table. Log with `defmt`'s
//! macros.

use core::panic::PanicInfo;
use cortex_m_rt::ExceptionFrame;

/// Reports a panic as an `error` frame (file, line, message) and ends the
/// run with failure.
pub fn panic(info: &PanicInfo) -> ! {
    if super::first_panic() {
        // On one line: `PanicInfo`'s Display puts the message on a second.
        let message = info.message();
        match info.location() {
            Some(at) => ::defmt::error!("panic at {}: {}", at, ::defmt::Display2Format(&message)),
            None => ::defmt::error!("panic: {}", ::defmt::Display2Format(&message)),
        }
    }
    super::exit(false)
}

/// Reports a HardFault as an `error` frame (the stacked pc, lr and xpsr of
/// the faulting code) and ends the run with failure.
pub fn hard_fault(frame: &ExceptionFrame) -> ! {
    ::defmt::error!(
        "hard fault: pc {=u32:#010x}, lr {=u32:#010x}, xpsr {=u32:#010x}",
        frame.pc(),
        frame.lr(),
        frame.xpsr()
    );
    super::exit(false)
}
