//! Rules that survive power loss: a store on a NOR flash.
//!
//! [`RuleStore`] keeps copies of the five rule bases of the robot's
//! hierarchy in a region of a NOR flash (`embedded-storage-async`'s
//! `NorFlash`), with [`sequential-storage`](https://docs.rs/sequential-storage)'s
//! map, **one node at a time**: a save serialises a node into a buffer the
//! caller lends (the device's transfer buffer, one rule base long) and
//! writes it in small items, then the next node, then a commit; a load
//! reads a node back into that buffer. No copy of the whole hierarchy is
//! ever held in RAM. A save cut at any write or erase leaves the previous
//! copy loadable, and a load is all or nothing: every node is checked
//! (CRC-32, then decoded and validated as a restore would) before any is
//! restored. A copy of another format, rules encoding, numeric type or
//! capacity is refused with its [`StoreError`], never decoded.
//!
//! The rules come and go through [`NodeRules`] (the device's
//! hierarchy); where they are kept is a [`Persist`]: a [`RuleStore`]
//! (feature `storage`) or [`NoStorage`].
//!
//! How a copy is laid out, and why an interrupted save cannot hurt the
//! previous copy, is in [`RuleStore`]'s documentation. Everything but
//! [`StoreError`], [`Layout`], [`NodeRules`], [`Persist`] and
//! [`NoStorage`] needs the `storage` feature, which brings in
//! `sequential-storage`, `embedded-storage-async` and `embassy-futures`.
//!
// Without the feature, `RuleStore` links to this module, which names it.
#![cfg_attr(feature = "storage", doc = "[`RuleStore`]: crate::storage::RuleStore")]
#![cfg_attr(not(feature = "storage"), doc = "[`RuleStore`]: self")]

mod error;
#[cfg(feature = "storage")]
mod format;
mod layout;
#[cfg(feature = "storage")]
mod ram;
#[cfg(feature = "storage")]
mod store;
#[cfg(all(test, feature = "storage"))]
mod tests;

use crate::robot::Node;
pub use error::StoreError;
#[cfg(feature = "storage")]
pub use format::{MAX_PARTS, PART_BYTES, RULES_ENCODING, STORE_FORMAT};
pub use layout::Layout;
#[cfg(feature = "storage")]
pub use ram::{Cut, RamFlash, RamFlashError};
#[cfg(feature = "storage")]
pub use store::{RuleStore, ITEM_BYTES};

/// The rule bases a store saves and restores, one node at a time, in
/// their postcard bytes.
pub trait NodeRules {
    /// The numeric type and capacities of the rules.
    fn layout(&self) -> Layout;

    /// Serialises `node`'s rule base into `buf`; returns its length.
    ///
    /// # Errors
    ///
    /// [`StoreError::TooLarge`] when it does not fit `buf`.
    fn snapshot(&self, node: Node, buf: &mut [u8]) -> Result<usize, StoreError>;

    /// Checks that `bytes` would restore into `node` (decoded and
    /// validated), changing nothing. A load checks every node before it
    /// restores any.
    ///
    /// # Errors
    ///
    /// [`StoreError::Decode`] when they would not.
    fn check(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError>;

    /// Restores `node` from `bytes`, which [`NodeRules::check`] passed.
    ///
    /// # Errors
    ///
    /// [`StoreError::Decode`] when they do not restore after all.
    fn restore(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError>;
}

/// Where a device keeps its rules across power loss: a [`RuleStore`]
/// (feature `storage`), or [`NoStorage`]. Both calls lend the store a
/// buffer for one node's bytes.
///
#[cfg_attr(feature = "storage", doc = "[`RuleStore`]: RuleStore")]
#[cfg_attr(not(feature = "storage"), doc = "[`RuleStore`]: self")]
pub trait Persist {
    /// Writes a new copy of `rules`; the previous copy stays loadable until
    /// this one is complete.
    ///
    /// # Errors
    ///
    /// Why it could not ([`StoreError`]); the previous copy is then still
    /// the newest.
    fn save(&mut self, rules: &dyn NodeRules, buf: &mut [u8]) -> Result<(), StoreError>;

    /// Restores the newest copy written whole into `rules`, every node or
    /// none; `false` when there is none.
    ///
    /// # Errors
    ///
    /// Why the newest intact copy cannot be used ([`StoreError`]). Nothing
    /// was restored, unless the flash failed between the check and the
    /// restore ([`StoreError::Flash`] after a first
    /// [`NodeRules::restore`]).
    fn load(&mut self, rules: &mut dyn NodeRules, buf: &mut [u8]) -> Result<bool, StoreError>;
}

/// No storage: a save and a load are refused with
/// [`StoreError::NoStorage`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoStorage;

impl Persist for NoStorage {
    fn save(&mut self, _: &dyn NodeRules, _: &mut [u8]) -> Result<(), StoreError> {
        Err(StoreError::NoStorage)
    }

    fn load(&mut self, _: &mut dyn NodeRules, _: &mut [u8]) -> Result<bool, StoreError> {
        Err(StoreError::NoStorage)
    }
}
