//! The records a copy is made of, as they lie in the map.
//!
//! A copy is the postcard bytes of the five nodes' rule bases, each cut into
//! *parts* of at most [`PART_BYTES`], and a *commit* that names the copy's
//! generation and each node's length and CRC-32. Parts and commit live in
//! one of two *slots*; a save writes the slot that does not hold the newest
//! intact copy, parts first and commit last.
//!
//! - key `slot * 0x80 + node * 0x10 + i` (`i <` [`MAX_PARTS`]): part `i` of
//!   `node`, the copy's generation (u32, little-endian) and then its bytes;
//! - key `slot * 0x80 + 0x7F`: the commit, [`COMMIT_BYTES`] little-endian
//!   bytes: format (u16), generation (u32), rules encoding (u16), numeric
//!   type name (8 bytes), capacities (5 x u16), then per node its length
//!   (u16) and CRC-32 (u32).
//!
//! The format and the generation stay the first six bytes in every format,
//! so a copy of another format is still ordered by age and refused by name.

use super::Layout;
use crate::robot::{Node, NodeMap, NODES};

/// The version of the records above; a copy of another is refused
/// ([`StoreError::Format`](super::StoreError::Format)). Format 1 held the
/// whole hierarchy's bytes as one stream.
pub const STORE_FORMAT: u16 = 2;

/// The version of the rule bases' encoding in a copy (their postcard
/// form): bumped when the engine's rule bases encode differently, and
/// independent of the link's protocol version, so that a protocol change
/// leaves saved rules loadable. A copy of another is refused
/// ([`StoreError::Version`](super::StoreError::Version)). Copies written
/// before it existed hold the protocol version there (7 or 8) and are
/// refused.
pub const RULES_ENCODING: u16 = 1;

/// Bytes of a node's rule base in one part: a part, its key and its header
/// fill a map item of 244 bytes, four of which fit a 1 KiB page (the
/// nRF51's) with the map's overhead.
pub const PART_BYTES: usize = 239;

/// Parts of one node, at most: 16 x 239 bytes, more than the largest rule
/// base the device sends ([`SNAPSHOT_BYTES`](crate::robot::SNAPSHOT_BYTES)).
pub const MAX_PARTS: usize = 16;

const _: () = assert!(
    MAX_PARTS * PART_BYTES >= crate::robot::SNAPSHOT_BYTES,
    "a node's parts must hold the largest rule base the device sends"
);

/// The two slots, written in turn.
pub(super) const SLOTS: [u8; 2] = [0, 1];

/// Bytes of a part before its share of the node: the generation.
pub(super) const PART_HEADER: usize = 4;

/// Bytes of a commit.
pub(super) const COMMIT_BYTES: usize = 2 + 4 + 2 + 8 + 2 * NODES + (2 + 4) * NODES;

/// The map key of part `index` of `node` in `slot`.
pub(super) fn part_key(slot: u8, node: Node, index: usize) -> u8 {
    // node < NODES and index < MAX_PARTS: below 0x50.
    slot * 0x80 + (node.index() * 0x10 + index) as u8
}

/// The map key of `slot`'s commit.
pub(super) fn commit_key(slot: u8) -> u8 {
    slot * 0x80 + 0x7F
}

/// One node's bytes in a copy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct NodeRecord {
    pub(super) len: u16,
    pub(super) crc: u32,
}

impl NodeRecord {
    /// Parts its bytes are cut into.
    pub(super) fn parts(&self) -> usize {
        usize::from(self.len).div_ceil(PART_BYTES)
    }
}

/// What a commit says about its copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Commit {
    /// Counts saves: the newest copy has the highest.
    pub(super) generation: u32,
    /// The [`RULES_ENCODING`] of the rules it holds.
    pub(super) encoding: u16,
    /// Numeric type and capacities of the rules.
    pub(super) layout: Layout,
    /// Each node's length and CRC-32, in node order.
    pub(super) nodes: NodeMap<NodeRecord>,
}

/// A commit as it was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Found {
    /// Of this format.
    Commit(Commit),
    /// Of another format: only its age is known.
    Foreign { format: u16, generation: u32 },
}

impl Found {
    /// The generation of the copy it announces.
    pub(super) fn generation(&self) -> u32 {
        match self {
            Found::Commit(commit) => commit.generation,
            Found::Foreign { generation, .. } => *generation,
        }
    }
}

/// Little-endian fields, read in order.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*head)
    }
    fn u16(&mut self) -> Option<u16> {
        self.take().map(u16::from_le_bytes)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
}

impl Commit {
    /// The commit's bytes.
    pub(super) fn encode(&self) -> [u8; COMMIT_BYTES] {
        let mut out = [0; COMMIT_BYTES];
        let mut at = 0;
        let mut put = |bytes: &[u8]| {
            out[at..at + bytes.len()].copy_from_slice(bytes);
            at += bytes.len();
        };
        put(&STORE_FORMAT.to_le_bytes());
        put(&self.generation.to_le_bytes());
        put(&self.encoding.to_le_bytes());
        put(&self.layout.numeric);
        for capacity in self.layout.capacities.into_values() {
            put(&capacity.to_le_bytes());
        }
        for node in self.nodes.values() {
            put(&node.len.to_le_bytes());
            put(&node.crc.to_le_bytes());
        }
        out
    }

    /// A commit value as the map returns it; `None` if it is too short to
    /// tell even its format and generation.
    pub(super) fn parse(value: &[u8]) -> Option<Found> {
        let mut r = Reader(value);
        let format = r.u16()?;
        let generation = r.u32()?;
        let foreign = Found::Foreign { format, generation };
        if format != STORE_FORMAT || value.len() != COMMIT_BYTES {
            return Some(foreign);
        }
        let encoding = r.u16()?;
        let numeric = r.take()?;
        let mut capacities = NodeMap::splat(0);
        for (_, capacity) in capacities.iter_mut() {
            *capacity = r.u16()?;
        }
        let mut nodes = NodeMap::splat(NodeRecord::default());
        for (_, node) in nodes.iter_mut() {
            node.len = r.u16()?;
            node.crc = r.u32()?;
        }
        Some(Found::Commit(Commit {
            generation,
            encoding,
            layout: Layout {
                numeric,
                capacities,
            },
            nodes,
        }))
    }
}

/// A part as the map returns it: the generation, then its bytes; `None` if
/// too short.
pub(super) fn parse_part(value: &[u8]) -> Option<(u32, &[u8])> {
    let (generation, bytes) = value.split_first_chunk::<PART_HEADER>()?;
    Some((u32::from_le_bytes(*generation), bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_commit_reads_back_and_another_format_keeps_its_age() {
        let nodes = NodeMap::from_fn(|node| NodeRecord {
            len: 700 + node.index() as u16,
            crc: 0xDEAD_BEE0 + node.index() as u32,
        });
        let commit = Commit {
            generation: 0x0102_0304,
            encoding: 7,
            layout: Layout::of::<crate::I16F16>(NodeMap::splat(32)),
            nodes,
        };
        let bytes = commit.encode();
        assert_eq!(Commit::parse(&bytes), Some(Found::Commit(commit)));
        let mut other = bytes;
        other[0] = 9;
        assert_eq!(
            Commit::parse(&other),
            Some(Found::Foreign {
                format: 9,
                generation: 0x0102_0304
            })
        );
        assert_eq!(Commit::parse(&bytes[..5]), None);
        assert_eq!(parse_part(&[1, 0, 0, 0, 7, 8]), Some((1, &[7, 8][..])));
        assert_eq!(nodes[Node::Chase].parts(), 3);
    }
}
