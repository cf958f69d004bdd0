//! What a device asks of storage: the rules kept ([`NodeRules`]) and where
//! ([`Persist`]). A file of their own, not `storage/mod.rs`, so that the
//! store names them without importing the module that gathers it.

use super::error::StoreError;
use super::layout::Layout;
use crate::robot::Node;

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
#[cfg_attr(feature = "storage", doc = "[`RuleStore`]: crate::storage::RuleStore")]
#[cfg_attr(not(feature = "storage"), doc = "[`RuleStore`]: crate::storage")]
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
