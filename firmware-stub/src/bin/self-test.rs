//! The self-test program: trains one system on the bit-copy task and prints
//! `firmware-stub ok: ...` with its accuracy and a checksum of its rules
//! (`firmware_stub::self_test`); exits with success if it learned.

#![no_std]
#![no_main]

use cortex_m_rt::{entry, exception, ExceptionFrame};
use firmware_stub::board::Board;
use firmware_stub::console::{self, text};
use firmware_stub::self_test::SelfTest;

#[entry]
fn main() -> ! {
    let Some(_board) = Board::take() else {
        console::exit(false)
    };
    let test = SelfTest::run();
    console::exit(test.passed())
}

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    text::hard_fault(frame)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    text::panic(info)
}
