//! Where the link program keeps its rules across power loss: a
//! `lcs_nostd::storage::RuleStore` on the board's flash
//! (`firmware_stub::flash`: the NVMC of the micro:bit and of the micro:bit
//! v2, the RAM flash of mps2-an386). A copy passes one node at a time
//! through the device's transfer buffer, so the store's statics are a few
//! bytes, and a save fits the stack the device leaves on QEMU's micro:bit
//! (nRF51, 16 KiB of RAM), whose link test saves and loads.

use firmware_stub::flash::{self, Flash, REGION};
use firmware_stub::Number;
use lcs_nostd::protocol::{Device, ProtocolError};
use lcs_nostd::storage::{RuleStore, StoreError};

/// The rule store on the board's flash.
pub type Store = RuleStore<&'static mut Flash>;

/// Learning settles between the saves the firmware makes by itself:
/// a trained robot loses at most this many cycles of learning at a
/// power loss. At 1,000, a 300,000-step training saves 300 times.
pub const SAVE_EVERY: u32 = 1000;

/// The store over the board's flash, once. Not inlined: a RAM
/// flash is built on this frame, which the caller then paints over.
#[inline(never)]
pub fn take() -> Option<Store> {
    flash::take().and_then(|f| RuleStore::new(f, REGION).ok())
}

/// Restores the device's rules from the store's newest copy, and
/// says how it went. Not inlined, as `start_device`.
#[inline(never)]
pub fn restore<const N: usize, const X: usize, const K: usize>(
    device: &mut Device<Number, N, X, K>,
    store: &mut Store,
) {
    match device.load_rules(store) {
        Ok(false) => defmt::info!("flash: no saved rules, fresh ones"),
        Ok(true) => defmt::info!("flash: the newest saved rules restored"),
        // Never written by the store, or damaged: nothing in it can
        // load, and a save needs it readable.
        Err(ProtocolError::Storage(StoreError::Corrupted)) => match store.erase() {
            Ok(()) => defmt::warn!("flash: the region was unreadable, erased; fresh rules"),
            Err(error) => defmt::error!("flash: the unreadable region does not erase: {}", error),
        },
        Err(error) => defmt::warn!("flash: saved rules refused: {}", error),
    }
}
