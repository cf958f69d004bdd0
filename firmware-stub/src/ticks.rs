//! Time measurement with SysTick, the core's 24-bit timer on every
//! Cortex-M. DWT's cycle counter reads 0 under QEMU; SysTick on the core
//! clock does count.
//!
//! SysTick runs free on the core clock (`SystClkSource::Core`) from the
//! largest reload, `0x00FF_FFFF`, so it wraps every 2^24 ticks. A measurement
//! takes the 24-bit difference of two readings, which is right across one
//! wrap, so **a measured region must be shorter than 2^24 ticks** (0.67 s at
//! 25 MHz); a longer one comes out short by a multiple of 2^24.
//!
//! The firmware reports ticks; the host turns them into instructions
//! (`cargo xtask measure`, one formula, `xtask/src/measure.rs`): under QEMU
//! `-icount shift=6,align=off,sleep=off` an instruction takes 2^6 = 64 ns of
//! virtual time and a tick lasts one period of the board's core clock
//! (`board::CORE_CLOCK_HZ`, recorded in the ELF by [`board_note!`]): 40 ns
//! on `mps2-an386` (25 MHz), 62.5 ns on `microbit` (16 MHz), so
//! instructions = ticks * 40 / 64 there. The count includes the first of the
//! two counter reads: 1000 `nop`s between them read as 1601.6 ticks on
//! `mps2-an386`, i.e. 1001 instructions (checked by the `measure` program's
//! calibration). QEMU counts instructions, not cycles. Without `-icount`
//! ticks follow the host's clock and mean little.
//!
//! [`board_note!`]: crate::board_note

use core::sync::atomic::{compiler_fence, Ordering};
use cortex_m::peripheral::{syst::SystClkSource, SYST};

/// SysTick's reload: the counter's full 24 bits.
pub const RELOAD: u32 = 0x00FF_FFFF;

/// SysTick, free-running as a 24-bit down-counter for [`Ticks::measure`].
/// Its interrupt stays off.
pub struct Ticks {
    _syst: SYST,
}

impl Ticks {
    /// Takes SysTick over: core clock, reload [`RELOAD`], counting, no interrupt.
    pub fn new(mut syst: SYST) -> Self {
        syst.disable_counter();
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        Ticks { _syst: syst }
    }

    /// The counter now (counts down from [`RELOAD`] to 0, then reloads).
    pub fn now(&self) -> u32 {
        SYST::get_current()
    }

    /// Ticks from the reading `start` (an earlier [`Ticks::now`]) to `end`,
    /// right across at most one wrap.
    pub const fn elapsed(start: u32, end: u32) -> u32 {
        start.wrapping_sub(end) & RELOAD
    }

    /// Runs `region` and returns the ticks it took, counted between two
    /// counter reads around it; the result includes the cost of one read and
    /// the call (see the `measure` program's `empty` figure for how much).
    /// `region` must take fewer than 2^24 ticks (see the module docs).
    pub fn measure<F: FnOnce()>(&mut self, region: F) -> u32 {
        let start = self.now();
        compiler_fence(Ordering::SeqCst);
        region();
        compiler_fence(Ordering::SeqCst);
        let end = self.now();
        Self::elapsed(start, end)
    }
}
