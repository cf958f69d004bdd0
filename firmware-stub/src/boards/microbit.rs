//! QEMU `microbit`, the BBC micro:bit (nRF51822, Cortex-M0, 16 MHz;
//! `memory-microbit.x`: 256 KiB flash, 16 KiB RAM), for the
//! `thumbv6m-none-eabi` build: UART0, the serial link's port ([`Uart`]), and
//! SysTick for measurement ([`Ticks`]).

mod uart;

pub use crate::ticks::Ticks;
pub use crate::Board;
/// The link's UART: UART0.
pub type Uart = uart::Uart0;

/// The core clock, which SysTick counts.
pub const CORE_CLOCK_HZ: u32 = 16_000_000;

/// An address where nothing answers, so a read bus-faults (the `fault`
/// program): between the RAM and the peripherals at 0x4000_0000. (QEMU's
/// nRF51 answers reads at 0xF000_0000 and above with zeros.)
pub const UNMAPPED: usize = 0x3000_0000;

/// Macro-classifier slots of the measure program's XCS
/// (`measure::report_xcs`; its micro-classifiers stay bounded at 400, so a
/// full learner deletes). 42 bytes each: at 64 the learner's static takes
/// 3,072 bytes and the program's statics 12,440, which leaves 3,944 bytes of
/// stack, about 1,000 of them never used; at 96 (13,784 bytes of statics)
/// the stack runs into the statics.
pub const XCS_SLOTS: usize = 64;

crate::board_note!("microbit", CORE_CLOCK_HZ);

impl Board {
    /// Sets up UART0 (115200 baud, polled: TX P0.24, RX P0.25) and SysTick;
    /// `None` on a second call (it takes the core peripherals through
    /// [`cortex_m::Peripherals::take`]).
    pub fn take() -> Option<Self> {
        let core = cortex_m::Peripherals::take()?;
        Some(Board {
            uart: Uart::new(),
            ticks: Ticks::new(core.SYST),
        })
    }
}
