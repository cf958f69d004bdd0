//! The link program: the device end of the serial link. The robot hierarchy
//! (5 x 48 classifiers) lives in static memory and answers the host's
//! frames on UART0 (`lcs_nostd::protocol::Device`), no heap.
//!
//! It logs with `defmt` on the board's console (semihosting on QEMU, RTT on
//! the micro:bit v2): boot, session events ([`session`]), panics and faults.
//! Decode it with the ELF: `cargo xtask qemu` (the runner),
//! `host_sim::target_log`, or on the board `probe-rs run` (`cargo xtask
//! flash`).

#![no_std]
#![no_main]

mod session;

use cortex_m_rt::entry;
use firmware_stub::board::{Board, Uart};
use firmware_stub::console;
use firmware_stub::Number;
use lcs_nostd::Strength;

/// Identifies this firmware in the link's handshake.
const BUILD: &str = concat!("firmware-stub ", env!("CARGO_PKG_VERSION"));

#[entry]
fn main() -> ! {
    let Some(board) = Board::take() else {
        console::exit(false)
    };
    serve(board.uart)
}

/// The device end of the link: every frame from UART0 gets its answer.
fn serve(mut uart: Uart) -> ! {
    use embedded_io::{Read, Write};
    use lcs_nostd::protocol::Device;
    let Ok(device) = Device::<Number>::new(lcs_nostd::robot::robot_params(), 1, BUILD) else {
        defmt::error!("bad configuration");
        console::exit(false)
    };
    let Some(device) = cortex_m::singleton!(: Device<Number> = device) else {
        console::exit(false)
    };
    defmt::info!(
        "boot: {=str}, {=str}, classifiers per node {}, protocol v{=u16}",
        BUILD,
        Number::NAME,
        lcs_nostd::robot::CAPACITIES,
        lcs_nostd::protocol::PROTOCOL_VERSION
    );
    let mut session = session::Log::new();
    let mut buf = [0u8; 64];
    loop {
        let Ok(count) = uart.read(&mut buf);
        device.receive_observed(
            &buf[..count],
            |reply| {
                let Ok(()) = uart.write_all(reply);
            },
            |reply| session.reply(reply),
        );
    }
}

firmware_stub::console_handlers!(defmt);
