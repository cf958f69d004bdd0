//! The device's rules as a store saves and restores them, one node at a
//! time ([`NodeRules`]).

use crate::classifier::EncodedRules;
use crate::robot::{wiring, Hierarchy, Inputs, Node, NodeMap, Wiring};
use crate::storage::{Layout, NodeRules, StoreError};
use crate::strength::Strength;

/// A hierarchy lent to a store, with the seed a restore for other inputs
/// or another wiring rebuilds it from (on its own parameters).
pub(super) struct StoredRules<'a, S: Strength, const N: usize, const X: usize, const K: usize> {
    robot: &'a mut Hierarchy<S, N, X, K>,
    seed: u64,
    /// Bit `i` set while the nodes checked so far all have the shapes
    /// [`wiring::LAYOUTS`]`[i]` gives them.
    candidates: u8,
    /// Whether a node was restored: the hierarchy is then the copy's, in
    /// part if the load failed.
    pub(super) restored: bool,
}

impl<'a, S: Strength, const N: usize, const X: usize, const K: usize> StoredRules<'a, S, N, X, K> {
    /// `robot`, nothing checked or restored yet.
    pub(super) fn new(robot: &'a mut Hierarchy<S, N, X, K>, seed: u64) -> Self {
        Self {
            robot,
            seed,
            candidates: (1 << wiring::LAYOUTS.len()) - 1,
            restored: false,
        }
    }

    /// What level 1 of the copy reads and how its lists are wired, once
    /// every node is checked: the first layout all its shapes fit.
    pub(super) fn layout(&self) -> Option<(Inputs, Wiring)> {
        let first = self.candidates.trailing_zeros() as usize;
        wiring::LAYOUTS.get(first).copied()
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> NodeRules
    for StoredRules<'_, S, N, X, K>
{
    fn layout(&self) -> Layout {
        Layout::of::<S>(NodeMap::splat(N))
    }

    fn snapshot(&self, node: Node, buf: &mut [u8]) -> Result<usize, StoreError> {
        self.robot
            .snapshot_node(node, buf)
            .map_err(|_| StoreError::TooLarge)
    }

    fn check(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError> {
        let rules = EncodedRules::<S>::parse::<N>(bytes).map_err(|_| StoreError::Decode)?;
        rules.validate().map_err(|_| StoreError::Decode)?;
        // Every node must have the shape one inputs and one wiring give
        // it: `CHASE`'s tells the inputs, `AVOID`'s the wiring.
        let shape = rules.shape();
        let fitting = wiring::LAYOUTS
            .iter()
            .enumerate()
            .filter(|(_, &(inputs, wiring))| wiring::fits(inputs, wiring, node, shape))
            .fold(0u8, |bits, (i, _)| bits | 1 << i);
        let candidates = self.candidates & fitting;
        if candidates == 0 {
            return Err(StoreError::Decode);
        }
        self.candidates = candidates;
        Ok(())
    }

    fn restore(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError> {
        let (inputs, wiring) = self.layout().ok_or(StoreError::Decode)?;
        if !self.restored && (inputs, wiring) != (self.robot.inputs(), self.robot.wiring()) {
            let params = *self.robot.params();
            self.robot
                .reset(params, self.seed, inputs, wiring)
                .map_err(|_| StoreError::Decode)?;
        }
        self.restored = true;
        self.robot
            .restore_node(node, bytes)
            .map_err(|_| StoreError::Decode)
    }
}
