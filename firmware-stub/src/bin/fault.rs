//! The fault program: reads an address where nothing is mapped
//! (`board::UNMAPPED`), so the bus faults and, with no BusFault handler enabled, the fault escalates to
//! HardFault. The handler must report it (`hard fault: pc ...`) and end the
//! run with failure at once; `cargo xtask fault-check` checks that QEMU
//! exits with status 1 within seconds, with the report.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use firmware_stub::board;
use firmware_stub::console::{self, text};

#[entry]
fn main() -> ! {
    let address = board::UNMAPPED;
    text::log(format_args!("fault: reading {address:#010x}"));
    // SAFETY: none needed by the program: the read is meant to fault, and the
    // HardFault handler ends the run without returning to this code. Should
    // it not fault, the value is only printed.
    let value = unsafe { core::ptr::read_volatile(address as *const u32) };
    text::log(format_args!("no fault: read {value:#010x}"));
    console::exit(false)
}

firmware_stub::console_handlers!(text);
