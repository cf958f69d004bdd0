//! The flash the rule store keeps the link program's rules in, per board:
//! [`Flash`], the store's [`REGION`] of it, and [`take`], which hands it
//! out once.
//!
//! - QEMU `microbit` (nRF51) and the micro:bit v2 (nRF52833): the NVMC
//!   ([`nvmc::Nvmc`]), the last pages of the program flash (16 of 1 KiB on
//!   the nRF51, 8 of 4 KiB on the nRF52833). Under QEMU what is written
//!   lasts as long as the run (QEMU lays the flash out anew from the ELF
//!   when it starts, with zeros where the ELF has nothing: the store finds
//!   the region unreadable until it erases it). On the nRF51 the link
//!   program and the storage check use it.
//! - QEMU `mps2-an386`, which has no flash controller: a [`RamFlash`] of
//!   16 pages of 1 KiB in RAM, in its own section (`.flash_ram`, not
//!   loaded and not zeroed, so `arm-none-eabi-size -A` and `cargo xtask
//!   size-report` show it apart from the program's statics). It stands in
//!   for the flash a real MCU has and survives nothing: it runs the store's
//!   code, so that `SaveRules` and `LoadRules` work within one boot.
//!
//! [`RamFlash`]: lcs_nostd::storage::RamFlash

use core::ops::Range;

cfg_if::cfg_if! {
    if #[cfg(any(feature = "board-microbit", feature = "board-microbit-v2"))] {
        pub mod nvmc;

        /// The board's flash: the NVMC.
        pub type Flash = nvmc::Nvmc;
        /// The store's region: the last pages of the flash.
        pub const REGION: Range<u32> =
            (nvmc::FLASH_BYTES - nvmc::REGION_PAGES * nvmc::PAGE) as u32..nvmc::FLASH_BYTES as u32;

        /// The flash, once; `None` on a second call, or if the program
        /// image reaches into [`REGION`] (the memory layout does not keep it
        /// out, so this checks it).
        pub fn take() -> Option<&'static mut Flash> {
            if image_end() > REGION.start as usize {
                return None;
            }
            cortex_m::singleton!(: Flash = nvmc::Nvmc::new())
        }

        /// The first flash address past the program: its code and read-only
        /// data, then the initial values of `.data` (cortex-m-rt's symbols).
        fn image_end() -> usize {
            extern "C" {
                static __sidata: u8;
                static __sdata: u8;
                static __edata: u8;
            }
            // Only the addresses of the linker's symbols are taken; nothing
            // is read through them.
            let (load, start, end) = (
                core::ptr::addr_of!(__sidata) as usize,
                core::ptr::addr_of!(__sdata) as usize,
                core::ptr::addr_of!(__edata) as usize,
            );
            load + (end - start)
        }
    } else {
        use core::mem::MaybeUninit;

        /// Pages of the RAM flash: the nRF51's 1 KiB.
        pub const PAGE: usize = 1024;
        /// The board's flash: RAM, 16 pages.
        pub type Flash = lcs_nostd::storage::RamFlash<{ 16 * PAGE }, PAGE>;
        /// The store's region: all of it.
        pub const REGION: Range<u32> = 0..(16 * PAGE) as u32;

        /// The flash, erased, once; `None` on a second call. Not inlined:
        /// the flash is built on this function's stack, which its caller
        /// can then paint over (`crate::stack`).
        #[inline(never)]
        pub fn take() -> Option<&'static mut Flash> {
            // Not loaded and not zeroed (`memory-mps2-an386.x`): `take`
            // writes it before it is read.
            #[link_section = ".flash_ram"]
            static mut FLASH: MaybeUninit<Flash> = MaybeUninit::uninit();
            let first = cortex_m::singleton!(: () = ()).is_some();
            // SAFETY: only the first call gets here, so this is the one
            // reference ever made to FLASH.
            first.then(|| unsafe { (*core::ptr::addr_of_mut!(FLASH)).write(Flash::new()) })
        }
    }
}
