//! The UART echo program: sends back every byte UART0 receives until
//! [`END_OF_ECHO`], then prints "echo done" and exits with success (with
//! failure if the receiver overran). `cargo xtask uart-echo-check` drives it.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use embedded_io::{Read, Write};
use firmware_stub::board::Board;
use firmware_stub::console::{self, text};

/// Byte that ends the echo (ASCII EOT); it is not echoed.
const END_OF_ECHO: u8 = 0x04;

#[entry]
fn main() -> ! {
    let Some(Board { mut uart, .. }) = Board::take() else {
        console::exit(false)
    };
    let mut buf = [0u8; 64];
    loop {
        let Ok(count) = uart.read(&mut buf);
        let received = &buf[..count];
        let end = received.iter().position(|&byte| byte == END_OF_ECHO);
        let Ok(()) = uart.write_all(&received[..end.unwrap_or(count)]);
        if end.is_some() {
            let Ok(()) = uart.flush();
            // QEMU holds input back instead of overrunning; real hardware may not.
            let lost = uart.take_rx_overrun();
            text::log(format_args!(
                "echo done{}",
                if lost { ", RX overrun: bytes lost" } else { "" }
            ));
            console::exit(!lost)
        }
    }
}

firmware_stub::console_handlers!(text);
