//! QEMU `microbit`, the BBC micro:bit (nRF51822, Cortex-M0, 16 MHz;
//! `memory-microbit.x`: 256 KiB flash, 16 KiB RAM), for the
//! `thumbv6m-none-eabi` build: SysTick for measurement ([`Ticks`]). There is
//! no UART driver, so the programs that need one (`link`, `uart-echo`) do
//! not build for this board.

pub use crate::ticks::Ticks;
pub use crate::Board;

/// The board's name, as the programs print it.
pub const NAME: &str = "micro:bit";
/// The core clock, which SysTick counts.
pub const CORE_CLOCK_HZ: u32 = 16_000_000;
/// Size of the RAM region in `memory-microbit.x`.
pub const RAM_BYTES: usize = 16 * 1024;

/// An address where nothing answers, so a read bus-faults (the `fault`
/// program): between the RAM and the peripherals at 0x4000_0000. (QEMU's
/// nRF51 answers reads at 0xF000_0000 and above with zeros.)
pub const UNMAPPED: usize = 0x3000_0000;

crate::board_note!("microbit", CORE_CLOCK_HZ);

impl Board {
    /// Sets up SysTick; `None` on a second call (it takes the core
    /// peripherals through [`cortex_m::Peripherals::take`]).
    pub fn take() -> Option<Self> {
        let core = cortex_m::Peripherals::take()?;
        Some(Board {
            ticks: Ticks::new(core.SYST),
        })
    }
}
