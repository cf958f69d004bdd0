//! The self-test program: trains one system on the bit-copy task and prints
//! `firmware-stub ok: ...` with its accuracy and a checksum of its rules
//! (`firmware_stub::self_test`); exits with success if it learned.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use firmware_stub::board::Board;
use firmware_stub::console;
use firmware_stub::self_test::SelfTest;

#[entry]
fn main() -> ! {
    let Some(_board) = Board::take() else {
        console::exit(false)
    };
    let test = SelfTest::run();
    console::exit(test.passed())
}

firmware_stub::console_handlers!(text);
