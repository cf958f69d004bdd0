//! The console of a real board: RTT through the debug probe, read by
//! `probe-rs run`, which decodes the defmt frames with the ELF.

use core::fmt;
use cortex_m::peripheral::DCB;
// The defmt global logger: frames go to RTT up-channel 0.
use defmt_rtt as _;
// The panic handler: `panicked at ...` as a defmt error, then `udf`, which
// raises the HardFault that ends the run.
use panic_probe as _;

/// Ends the run with status 0 (`success`) or 1: with a debugger attached a
/// semihosting exit, which `probe-rs run` turns into its own exit status;
/// without one the core parks, since the semihosting call would fault.
pub fn exit(success: bool) -> ! {
    if DCB::is_debugger_attached() {
        super::semihosting_exit(success);
    }
    super::park()
}

/// Prints one line on the host's console: the text, formatted here, in a
/// defmt `println!` frame.
pub fn line(args: fmt::Arguments) {
    defmt::println!("{}", defmt::Display2Format(&args));
}

/// The panic handler of `console_handlers!`: none, `panic-probe` has it.
#[doc(hidden)]
#[macro_export]
macro_rules! __console_panic_handler {
    ($format:ident) => {};
}
