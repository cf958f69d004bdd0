//! QEMU `mps2-an386` (Cortex-M4F, 25 MHz; `memory-mps2-an386.x`: 4 MiB code
//! SRAM at 0x0, 4 MiB SRAM at 0x2000_0000): UART0, the serial link's port
//! ([`Uart`], CMSDK APB UART), and SysTick for measurement ([`Ticks`]).
//! Everything in the firmware that touches this machine rather than the
//! core lives here. The `thumbv6m-none-eabi` build boots here too: ARMv6-M
//! is a subset of ARMv7E-M.

mod uart;

pub use crate::ticks::Ticks;
pub use crate::Board;
/// The link's UART: UART0.
pub type Uart = uart::Uart0;

/// SYSCLK: the core clock (SysTick counts it) and the APB UARTs' clock.
pub const CORE_CLOCK_HZ: u32 = 25_000_000;

/// An address where nothing answers, so a read bus-faults (the `fault`
/// program): the top of the vendor-specific system region.
pub const UNMAPPED: usize = 0xFFFF_FFF0;

/// Macro-classifier slots of the measure program's XCS
/// (`measure::report_xcs`): as many as its micro-classifiers (400), as
/// host-sim sizes it; about 17 KB.
pub const XCS_SLOTS: usize = 400;

crate::board_note!("mps2-an386", CORE_CLOCK_HZ);

impl Board {
    /// Sets up UART0 (115200 baud, polled) and SysTick; `None` on a second
    /// call (it takes the core peripherals through
    /// [`cortex_m::Peripherals::take`]).
    pub fn take() -> Option<Self> {
        let core = cortex_m::Peripherals::take()?;
        Some(Board {
            uart: Uart::new(),
            ticks: Ticks::new(core.SYST),
        })
    }
}
