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
mod persist;
#[cfg(feature = "storage")]
mod ram;
#[cfg(feature = "storage")]
mod store;
#[cfg(all(test, feature = "storage"))]
mod tests;

pub use error::StoreError;
#[cfg(feature = "storage")]
pub use format::{MAX_PARTS, PART_BYTES, RULES_ENCODING, STORE_FORMAT};
pub use layout::Layout;
pub use persist::{NoStorage, NodeRules, Persist};
#[cfg(feature = "storage")]
pub use ram::{Cut, RamFlash, RamFlashError};
#[cfg(feature = "storage")]
pub use store::{RuleStore, ITEM_BYTES};
