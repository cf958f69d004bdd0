//! The console of the QEMU boards: semihosting, QEMU's stdout.

use core::fmt;
use cortex_m_semihosting::hprintln;
// The defmt global logger: frames go to the semihosting console.
use defmt_semihosting as _;

/// Ends the QEMU run with exit status 0 (`success`) or 1.
pub fn exit(success: bool) -> ! {
    super::semihosting_exit(success);
    // Without a semihosting host, `exit` returns: park the core.
    super::park()
}

/// Prints one line on the host's console.
pub fn line(args: fmt::Arguments) {
    hprintln!("{}", args);
}

/// The panic handler of `console_handlers!`: the format's `panic`.
#[doc(hidden)]
#[macro_export]
macro_rules! __console_panic_handler {
    ($format:ident) => {
        #[panic_handler]
        fn panic(info: &core::panic::PanicInfo) -> ! {
            $crate::console::$format::panic(info)
        }
    };
}
