//! The link program: the device end of the serial link. The robot hierarchy
//! (5 x 32 classifiers; with the feature `xcs`, up to five nodes on XCS in
//! 2,000 slots each), built in place in static memory, answers the host's
//! frames on UART0 (`lcs_nostd::protocol::Device`), no heap.
//!
//! It keeps its rules in the board's flash ([`store`]): at boot it restores the newest copy written whole, it saves
//! on the host's `SaveRules` (and restores on `LoadRules`), and it saves by
//! itself every [`store::SAVE_EVERY`] learning settles.
//!
//! It logs with `defmt` on the board's console (semihosting on QEMU, RTT on
//! the micro:bit v2): boot, session events ([`session`]), panics and faults.
//! Decode it with the ELF: `cargo xtask qemu` (the runner),
//! `host_sim::target_log`, or on the board `probe-rs run` (`cargo xtask
//! flash`).

#![no_std]
#![no_main]

mod session;
mod store;

use cortex_m_rt::entry;
use firmware_stub::board::{Board, Uart};
use firmware_stub::{console, Number};
use lcs_nostd::protocol::{Device, DeviceSlot};
#[cfg(feature = "xcs")]
use lcs_nostd::robot::{RULES_PER_SYSTEM, XCS_NODES, XCS_SLOTS};
use lcs_nostd::Strength;
use static_cell::ConstStaticCell;

/// Identifies this firmware in the link's handshake.
const BUILD: &str = concat!("firmware-stub ", env!("CARGO_PKG_VERSION"));

/// The device: without XCS nodes, or with the host's XCS hierarchy's.
#[cfg(not(feature = "xcs"))]
type LinkDevice = Device<Number>;
#[cfg(not(feature = "xcs"))]
type LinkSlot = DeviceSlot<Number>;
#[cfg(feature = "xcs")]
type LinkDevice = Device<Number, { RULES_PER_SYSTEM }, { XCS_SLOTS }, { XCS_NODES }>;
#[cfg(feature = "xcs")]
type LinkSlot = DeviceSlot<Number, { RULES_PER_SYSTEM }, { XCS_SLOTS }, { XCS_NODES }>;

#[entry]
fn main() -> ! {
    // Before the paint: a RAM flash (mps2-an386) is built on the stack.
    let Some(mut store) = store::take() else {
        defmt::error!("no flash for the rule store");
        console::exit(false)
    };
    firmware_stub::stack::paint();
    let Some(board) = Board::take() else {
        console::exit(false)
    };
    serve(board.uart, &mut store)
}

/// The device end of the link: every frame from UART0 gets its answer.
fn serve(mut uart: Uart, store: &mut store::Store) -> ! {
    use embedded_io::{Read, Write};
    let device = start_device();
    store::restore(device, store);
    let mut session = session::Log::new();
    let mut buf = [0u8; 64];
    loop {
        let Ok(count) = uart.read(&mut buf);
        device.receive_observed(
            &buf[..count],
            store,
            |reply| {
                let Ok(()) = uart.write_all(reply);
            },
            |reply| session.reply(reply),
        );
        match device.autosave(store::SAVE_EVERY, store) {
            Some(Ok(())) => {
                defmt::info!(
                    "saved the rules after {=u32} learning settles",
                    store::SAVE_EVERY
                )
            }
            Some(Err(error)) => defmt::warn!("saving the rules failed: {}", error),
            None => {}
        }
    }
}

/// Builds the device in its static and says so. Called once; not inlined,
/// so that its frames are gone from the stack while frames are served.
#[inline(never)]
fn start_device() -> &'static mut LinkDevice {
    // All zero bytes, so in .bss: the device is built in place, never on the
    // stack (the micro:bit's 16 KiB hold it once, not twice). Named into
    // .bss, so a vacant device that is not all zero fails to build instead
    // of taking its size again in flash as initialised data.
    #[unsafe(link_section = ".bss.device")]
    static SLOT: ConstStaticCell<LinkSlot> = ConstStaticCell::new(DeviceSlot::new());
    let Some(slot) = SLOT.try_take() else {
        defmt::error!("the device was started twice");
        console::exit(false)
    };
    let Ok(device) = slot.start(lcs_nostd::robot::robot_params(), 1, BUILD) else {
        defmt::error!("bad configuration");
        console::exit(false)
    };
    defmt::info!(
        "boot: {=str}, {=str}, classifiers per node {}, XCS nodes {=usize} of {=usize} slots, protocol v{=u16}",
        BUILD,
        Number::NAME,
        lcs_nostd::robot::CAPACITIES,
        if cfg!(feature = "xcs") { lcs_nostd::robot::XCS_NODES } else { 0 },
        if cfg!(feature = "xcs") { lcs_nostd::robot::XCS_SLOTS } else { 0 },
        lcs_nostd::protocol::PROTOCOL_VERSION
    );
    device
}

firmware_stub::console_handlers!(defmt);
