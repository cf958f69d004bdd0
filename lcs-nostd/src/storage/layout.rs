//! What identifies the rules in a copy beyond its bytes.

use crate::robot::NodeMap;
use crate::strength::Strength;

/// What a stored copy must match, beyond its bytes, to be restored: the
/// numeric type of its strengths and the capacity of each rule base.
/// Postcard's bytes do not say either, so a copy of another type could
/// decode into wrong strengths or a shorter rule base; the store compares
/// the layout first and refuses ([`StoreError::Numeric`],
/// [`StoreError::Capacity`]).
///
/// [`StoreError::Numeric`]: super::StoreError::Numeric
/// [`StoreError::Capacity`]: super::StoreError::Capacity
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The strength type's name ([`Strength::NAME`]), zero-padded; a longer
    /// name is cut.
    pub numeric: [u8; 8],
    /// Each node's capacity; a capacity above `u16::MAX` counts as
    /// `u16::MAX`.
    pub capacities: NodeMap<u16>,
}

impl Layout {
    /// The layout of five rule bases of `capacities` holding `S` strengths.
    pub fn of<S: Strength>(capacities: NodeMap<usize>) -> Self {
        let mut numeric = [0; 8];
        for (slot, byte) in numeric.iter_mut().zip(S::NAME.bytes()) {
            *slot = byte;
        }
        Self {
            numeric,
            capacities: capacities.map(|n| u16::try_from(n).unwrap_or(u16::MAX)),
        }
    }
}
