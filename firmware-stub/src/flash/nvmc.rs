//! The non-volatile memory controller of the nRF51 (nRF51 Series Reference
//! Manual, chapter "NVMC"), as QEMU `microbit` emulates it: 256 KiB of flash
//! at address 0 in pages of 1 KiB; and of the nRF52833 (micro:bit v2), whose
//! NVMC has the same registers at the same addresses, with 512 KiB in pages
//! of 4 KiB (built, never run: no board is attached here). A word is written by a store to its
//! address while `CONFIG` is `WEN`, and can only clear bits; a page is erased
//! by writing its address to `ERASEPAGE` while `CONFIG` is `EEN`; `READY`
//! reads 1 when the controller is idle. Polled: every operation is done
//! when its call returns, so the rule store's `block_on` never waits.

use crate::boards::registers::Registers;
use core::ptr;
use embedded_storage_async::nor_flash::{ErrorType, NorFlash, NorFlashErrorKind, ReadNorFlash};

/// Base of the NVMC's registers.
const NVMC: usize = 0x4001_E000;
/// Bit 0 set when the controller is ready.
const READY: usize = 0x400;
/// 0 read only, 1 write enabled (`WEN`), 2 erase enabled (`EEN`).
const CONFIG: usize = 0x504;
/// Writing a page's address erases it (with `EEN`).
const ERASEPAGE: usize = 0x508;
const CONFIG_REN: u32 = 0;
const CONFIG_WEN: u32 = 1;
const CONFIG_EEN: u32 = 2;

cfg_if::cfg_if! {
    if #[cfg(feature = "board-microbit")] {
        /// Bytes of a page (the code region's pages on the nRF51822).
        pub const PAGE: usize = 1024;
        /// Bytes of the flash (the micro:bit's nRF51822: 256 pages).
        pub const FLASH_BYTES: usize = 256 * PAGE;
        /// Pages of the rule store's region, at the end of the flash.
        pub const REGION_PAGES: usize = 16;
    } else {
        /// Bytes of a page (the nRF52833's).
        pub const PAGE: usize = 4096;
        /// Bytes of the flash (the micro:bit v2's nRF52833: 128 pages).
        pub const FLASH_BYTES: usize = 128 * PAGE;
        /// Pages of the rule store's region, at the end of the flash.
        pub const REGION_PAGES: usize = 8;
    }
}
/// Bytes of a word, the unit of reads and writes.
const WORD: usize = 4;

/// The NVMC, owned: only [`super::take`] makes one.
#[derive(Debug)]
pub struct Nvmc {
    registers: Registers,
}

impl Nvmc {
    pub(super) fn new() -> Self {
        Self {
            // SAFETY: the NVMC's register block, always mapped on the nRF51
            // and nRF52833; only `super::take` makes an Nvmc, once.
            registers: unsafe { Registers::new(NVMC) },
        }
    }

    fn wait_ready(&self) {
        while self.registers.read(READY) & 1 == 0 {
            core::hint::spin_loop();
        }
    }

    fn set_config(&mut self, mode: u32) {
        self.registers.write(CONFIG, mode);
        self.wait_ready();
    }

    /// `offset..offset + len` inside the flash, on `align` boundaries.
    fn check(offset: u32, len: usize, align: usize) -> Result<usize, NorFlashErrorKind> {
        let start = offset as usize;
        match start.checked_add(len) {
            Some(end) if end <= FLASH_BYTES => {}
            _ => return Err(NorFlashErrorKind::OutOfBounds),
        }
        if !start.is_multiple_of(align) || !len.is_multiple_of(align) {
            return Err(NorFlashErrorKind::NotAligned);
        }
        Ok(start)
    }
}

impl ErrorType for Nvmc {
    type Error = NorFlashErrorKind;
}

impl ReadNorFlash for Nvmc {
    const READ_SIZE: usize = WORD;

    async fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        let start = Self::check(offset, bytes.len(), WORD)?;
        for (i, word) in bytes.chunks_exact_mut(WORD).enumerate() {
            // SAFETY: the address is a word of the flash (checked above),
            // which is always mapped and readable.
            let value = unsafe { ptr::read_volatile((start + i * WORD) as *const u32) };
            word.copy_from_slice(&value.to_le_bytes());
        }
        Ok(())
    }

    fn capacity(&self) -> usize {
        FLASH_BYTES
    }
}

impl NorFlash for Nvmc {
    const WRITE_SIZE: usize = WORD;
    const ERASE_SIZE: usize = PAGE;

    async fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        let len = to.checked_sub(from).ok_or(NorFlashErrorKind::OutOfBounds)?;
        let start = Self::check(from, len as usize, PAGE)?;
        self.set_config(CONFIG_EEN);
        for page in (start..start + len as usize).step_by(PAGE) {
            // A page of the flash (checked above); erasing it changes no
            // RAM. The store's region lies past the program (`super::take`
            // checks it).
            self.registers.write(ERASEPAGE, page as u32);
            self.wait_ready();
        }
        self.set_config(CONFIG_REN);
        Ok(())
    }

    async fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        let start = Self::check(offset, bytes.len(), WORD)?;
        self.set_config(CONFIG_WEN);
        for (i, word) in bytes.chunks_exact(WORD).enumerate() {
            let value = u32::from_le_bytes([word[0], word[1], word[2], word[3]]);
            // SAFETY: a word of the flash (checked above) written while
            // CONFIG is WEN: the NVMC programs it; no RAM changes.
            unsafe { ptr::write_volatile((start + i * WORD) as *mut u32, value) };
            self.wait_ready();
        }
        self.set_config(CONFIG_REN);
        Ok(())
    }
}
