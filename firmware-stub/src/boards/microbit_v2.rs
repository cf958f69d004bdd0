//! The BBC micro:bit v2, real hardware (nRF52833, Cortex-M4F at 64 MHz;
//! `memory-microbit-v2.x`: 512 KiB flash, 128 KiB RAM): UARTE0 on the pins
//! the interface chip bridges to its USB serial port, the serial link's
//! port ([`Uart`], through `nrf52833-hal`), and SysTick for measurement
//! ([`Ticks`]). Everything in the firmware that touches this board rather
//! than the core lives here.
//!
//! There is no QEMU machine for it: the board note names the chip for
//! probe-rs instead (`cargo xtask flash`), and the console is RTT through
//! the debug probe (`console-rtt`, [`crate::console`]).

mod uart;

pub use crate::ticks::Ticks;
pub use crate::Board;
use nrf52833_hal::clocks::Clocks;
use nrf52833_hal::gpio::{p0, p1, Level};
use nrf52833_hal::pac;

/// The link's UART: UARTE0.
pub type Uart = uart::Uarte0;

/// The core clock (HCLK, 64 MHz from the high-frequency clock), which
/// SysTick counts.
pub const CORE_CLOCK_HZ: u32 = 64_000_000;

/// An address where nothing answers, so a read bus-faults (the `fault`
/// program): between the RAM (which ends at 0x2002_0000) and the peripherals
/// at 0x4000_0000, where the nRF52833 maps nothing.
pub const UNMAPPED: usize = 0x3000_0000;

crate::board_note!(
    board = "microbit-v2",
    probe_rs_chip = "nRF52833_xxAA",
    CORE_CLOCK_HZ
);

impl Board {
    /// Starts the crystal oscillator, sets up UARTE0 (115200 baud, blocking:
    /// TX P0.06, RX P1.08, the interface chip's USB serial port) and
    /// SysTick; `None` on a second call (it takes the core and the device
    /// peripherals through [`cortex_m::Peripherals::take`] and the PAC's
    /// `Peripherals::take`).
    pub fn take() -> Option<Self> {
        let core = cortex_m::Peripherals::take()?;
        let device = pac::Peripherals::take()?;
        // The UART's baud rate is only as good as the high-frequency clock:
        // the crystal, not the internal RC oscillator. The clock keeps
        // running when `Clocks` is dropped.
        Clocks::new(device.CLOCK).enable_ext_hfosc();
        let p0 = p0::Parts::new(device.P0);
        let p1 = p1::Parts::new(device.P1);
        let txd = p0.p0_06.into_push_pull_output(Level::High).degrade();
        let rxd = p1.p1_08.into_floating_input().degrade();
        Some(Board {
            uart: Uart::new(device.UARTE0, txd, rxd),
            ticks: Ticks::new(core.SYST),
        })
    }
}
