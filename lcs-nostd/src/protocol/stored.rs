//! The device's rules as a store saves and restores them, one node at a
//! time ([`NodeRules`]).

use crate::classifier::EncodedRules;
use crate::robot::{wiring, Hierarchy, Inputs, Node, NodeMap};
use crate::storage::{Layout, NodeRules, StoreError};
use crate::strength::Strength;

/// A hierarchy lent to a store, with the seed a restore for other inputs
/// rebuilds it from (on its own parameters).
pub(super) struct StoredRules<'a, S: Strength, const N: usize> {
    robot: &'a mut Hierarchy<S, N>,
    seed: u64,
    /// What level 1 of the copy reads, once its first node is checked.
    pub(super) inputs: Option<Inputs>,
    /// Whether a node was restored: the hierarchy is then the copy's, in
    /// part if the load failed.
    pub(super) restored: bool,
}

impl<'a, S: Strength, const N: usize> StoredRules<'a, S, N> {
    /// `robot`, nothing checked or restored yet.
    pub(super) fn new(robot: &'a mut Hierarchy<S, N>, seed: u64) -> Self {
        Self {
            robot,
            seed,
            inputs: None,
            restored: false,
        }
    }
}

impl<S: Strength, const N: usize> NodeRules for StoredRules<'_, S, N> {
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
        // The first node tells the inputs its rules were made for; every
        // node must then have the shape those inputs give it.
        let shape = rules.shape();
        let inputs = match self.inputs {
            Some(inputs) => Some(inputs).filter(|&inputs| wiring::fits(inputs, node, shape)),
            None => wiring::inputs_for(node, shape),
        }
        .ok_or(StoreError::Decode)?;
        self.inputs = Some(inputs);
        Ok(())
    }

    fn restore(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError> {
        let inputs = self.inputs.ok_or(StoreError::Decode)?;
        if !self.restored && inputs != self.robot.inputs() {
            let params = *self.robot.params();
            self.robot
                .reset(params, self.seed, inputs)
                .map_err(|_| StoreError::Decode)?;
        }
        self.restored = true;
        self.robot
            .restore_node(node, bytes)
            .map_err(|_| StoreError::Decode)
    }
}
