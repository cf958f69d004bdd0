//! A peripheral's registers, for every board's polled drivers (the QEMU
//! boards' UARTs, the NVMC of the nRF51 and nRF52833).

use core::ptr;

/// A peripheral's 32-bit registers at a fixed address, with one owner.
#[derive(Debug)]
pub(crate) struct Registers {
    base: usize,
}

impl Registers {
    /// The block at `base`.
    ///
    /// # Safety
    ///
    /// `base` must be the word-aligned start of a register block that is
    /// always mapped as device memory, and the value returned its only
    /// owner: then reading or writing a register touches only the
    /// peripheral, never Rust-visible memory.
    pub(crate) const unsafe fn new(base: usize) -> Self {
        Self { base }
    }

    /// The register at `offset` (word-aligned, within the block).
    pub(crate) fn read(&self, offset: usize) -> u32 {
        // SAFETY: `new`'s contract; `offset` is one of the block's registers.
        unsafe { ptr::read_volatile((self.base + offset) as *const u32) }
    }

    /// Writes the register at `offset` (word-aligned, within the block).
    pub(crate) fn write(&mut self, offset: usize, value: u32) {
        // SAFETY: as in `read`; `&mut self` makes this the only access in flight.
        unsafe { ptr::write_volatile((self.base + offset) as *mut u32, value) }
    }
}
