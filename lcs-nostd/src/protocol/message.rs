//! The messages of the link: requests from the host, responses from the device.

use crate::params::Params;
use crate::robot::{Inputs, NodeMap, Percept, Plan, Trace, Wiring, XcsSetup};
use crate::system::Stats;
use serde::{Deserialize, Serialize};

/// Protocol version; a device refuses a host that speaks another, and a host
/// a device. Version 4: sequence numbers wrap from 65534 to 0 (see
/// [`super::seq`]), and an empty restore chunk is refused. Version 5: the
/// engine's errors [`Error::NotFinite`](crate::Error::NotFinite) and
/// [`Error::Encode`](crate::Error::Encode) can arrive in
/// [`ProtocolError::Engine`]. Version 6: [`CHUNK`] is 64 bytes (was 128),
/// so that requests and responses, passed by value through the device's
/// layers, fit a Cortex-M0's stack. Version 7: [`Request::SaveRules`] and
/// [`Request::LoadRules`] keep the rules in the device's flash, refused with
/// [`ProtocolError::Storage`]. Version 8: a request resent under the number
/// of the last one taken gets that reply again without running again (an
/// idempotent retry, see [`super::device`]); only another request or
/// another old number is refused as [`ProtocolError::Sequence`]; a request
/// refused for what it asks takes its number, as one that ran. Rules saved
/// by version 7 are refused as
/// [`StoreError::Version`](crate::storage::StoreError::Version).
/// [`Response::Stats`] also counts the saves that failed. Version 9: the
/// nodes that learn ([`Plan`]) and learned ([`Trace`]) are one byte, a
/// [`NodeSet`](crate::robot::NodeSet) (were five booleans). Version 10:
/// [`Request::Configure`] carries the [`Wiring`] too (a device starts with
/// the default, the raw wiring). Version 11: [`Params`] carries the
/// brigade's rule ([`Params::brigade`]) and internal state
/// ([`Params::memory`]), so a coordinator's list may hold four messages.
/// Version 12: [`Request::Configure`] carries which nodes run Wilson's XCS
/// ([`XcsSetup`]), [`DeviceInfo`] says how many a device holds and their
/// slots, and [`Request::XcsSnapshotBegin`] downloads an XCS node's
/// population, one macro-classifier a chunk. Version 13: [`XcsSetup`]
/// carries a `P#` per node ([`XcsSetup::p_hash_at`]).
pub const PROTOCOL_VERSION: u16 = 13;

/// Snapshot bytes per chunk.
pub const CHUNK: usize = 64;

/// What the host asks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Request {
    /// Opens a session; any sequence number is accepted and becomes the base.
    Hello {
        /// The host's protocol version.
        version: u16,
    },
    /// A fresh controller seeded with `seed`, the plan frozen.
    Reset {
        /// Controller seed.
        seed: u64,
    },
    /// A fresh controller with `params` (for every node), level 1 reading
    /// `inputs` and the lists wired by `wiring`, the nodes `xcs` names on
    /// Wilson's XCS, seeded with `seed`, the plan frozen; `params`,
    /// `inputs`, `wiring` and `xcs` also serve later `Reset`s. Invalid
    /// parameters, or more XCS nodes than the device holds, are refused and
    /// the old controller keeps running.
    Configure {
        /// Controller seed.
        seed: u64,
        /// The learning parameters.
        params: Params,
        /// What the level-1 systems read.
        inputs: Inputs,
        /// How the lists are wired.
        wiring: Wiring,
        /// The nodes on XCS, and how they learn.
        xcs: XcsSetup,
    },
    /// Restarts the controller's random streams from `seed`, keeping its rules.
    Reseed {
        /// Controller seed.
        seed: u64,
    },
    /// Which systems learn from now on.
    SetPlan(Plan),
    /// One cycle: percept in, the cycle's trace out.
    Step(Percept),
    /// The trainer's verdict on the last cycle: `rewards[node]` enters at
    /// each node that learned (0 for none, negative for a penalty), and the
    /// bucket brigade settles the cycle (see `Controller::settle`).
    Settle {
        /// Per node.
        rewards: NodeMap<f32>,
    },
    /// Ends an episode in every system.
    EndEpisode,
    /// Per-node counters.
    Stats,
    /// Serialises node `node`'s rule base for download.
    SnapshotBegin {
        /// Node index (`Node as u8`).
        node: u8,
    },
    /// Serialises the population of node `node`'s XCS learner for download
    /// (answered [`Response::XcsSnapshot`]): chunk `i` holds its
    /// macro-classifier `i`, postcard-encoded. Any request but a
    /// `SnapshotChunk` ends the download, since the population is read
    /// where it lies.
    XcsSnapshotBegin {
        /// Node index (`Node as u8`).
        node: u8,
    },
    /// Chunk `index` of the snapshot begun last.
    SnapshotChunk {
        /// Chunk index.
        index: u16,
    },
    /// Starts an upload of node `node`'s rule base of `len` bytes with CRC-32 `crc`.
    RestoreBegin {
        /// Node index.
        node: u8,
        /// Total bytes.
        len: u16,
        /// CRC-32 of the bytes.
        crc: u32,
    },
    /// The next chunk of the upload, in order.
    RestoreChunk {
        /// Chunk index, from 0.
        index: u16,
        /// The bytes, at least one.
        data: heapless::Vec<u8, CHUNK>,
    },
    /// Checks the upload and swaps it in; the old rules stay on any error.
    RestoreCommit,
    /// Writes the five rule bases to the device's flash as a new copy
    /// (answered [`Response::Saved`]); the previous copy stays until this
    /// one is whole. A download or upload under way is ended: the copy
    /// passes through the transfer buffer.
    SaveRules,
    /// Restores the newest whole copy from the device's flash, as at boot
    /// (answered [`Response::Loaded`]), every node or none; the rules stay
    /// on any error. A transfer under way is ended, as for a save.
    LoadRules,
}

/// What the device answers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Response {
    /// The session is open.
    Hello(DeviceInfo),
    /// Done, nothing to report.
    Done,
    /// The cycle's decisions.
    Trace(Trace),
    /// Per-node counters, and the device's own.
    Stats {
        /// Per node.
        nodes: NodeMap<Stats>,
        /// Saves of the rules that failed since boot, requested or made by
        /// the device itself every so many learning settles (an autosave's
        /// failure has no other way to the host).
        failed_saves: u32,
    },
    /// A snapshot is ready: `len` bytes in `chunks` chunks, CRC-32 `crc`.
    Snapshot {
        /// Total bytes.
        len: u16,
        /// CRC-32 of the bytes.
        crc: u32,
        /// Number of chunks.
        chunks: u16,
    },
    /// An XCS population is ready: `classifiers` chunks of one
    /// macro-classifier each, CRC-32 `crc` over their bytes in order.
    XcsSnapshot {
        /// Macro-classifiers, one a chunk.
        classifiers: u16,
        /// CRC-32 of the chunks' bytes, in order.
        crc: u32,
    },
    /// One chunk of the snapshot.
    Chunk {
        /// Chunk index.
        index: u16,
        /// The bytes.
        data: heapless::Vec<u8, CHUNK>,
    },
    /// The request was refused; the device's state is unchanged, but for
    /// the count when the session took the request
    /// ([`ProtocolError::took_number`]).
    Error(ProtocolError),
    /// The rules are in the device's flash.
    Saved,
    /// The newest copy in the device's flash is running (`found`), or the
    /// flash holds none and the rules are unchanged.
    Loaded {
        /// Whether there was a copy to restore.
        found: bool,
    },
}

/// What the device reports about itself.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DeviceInfo {
    /// The device's protocol version.
    pub version: u16,
    /// Strength type (`Strength::NAME`).
    pub numeric: heapless::String<8>,
    /// Classifiers per node.
    pub capacities: NodeMap<u16>,
    /// How many nodes may run Wilson's XCS (0: none).
    pub xcs_nodes: u8,
    /// Macro-classifier slots of each XCS node.
    pub xcs_slots: u16,
    /// Build identification.
    pub build: heapless::String<24>,
}

/// Why the device refused a request. New variants may come with a new
/// [`PROTOCOL_VERSION`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ProtocolError {
    /// The bytes were not a valid frame.
    Frame(crate::protocol::FrameError),
    /// The host speaks another protocol version.
    Version {
        /// The device's version.
        device: u16,
    },
    /// No `Hello` yet.
    NoSession,
    /// A sequence number other than the next one that is not the last
    /// request resent (an older number, a gap, or another request under
    /// the last number).
    Sequence {
        /// The number the device expected.
        expected: u16,
    },
    /// A node index above 4.
    Node,
    /// A chunk out of order, beyond the snapshot, or without a transfer begun.
    Transfer,
    /// The upload's length or CRC-32 does not match what `RestoreBegin` announced.
    Checksum,
    /// The rule base does not fit the device's buffer.
    TooLarge,
    /// The engine refused the request or the uploaded rules.
    Engine(crate::Error),
    /// A restore chunk without bytes.
    EmptyChunk,
    /// The device could not save or load its rules: it has no storage, the
    /// flash failed, or the saved copy is not for this firmware.
    Storage(crate::storage::StoreError),
    /// XCS does not run the node named.
    NotXcs,
    /// The rules of XCS nodes are not kept in flash: a save or a load
    /// while XCS runs a node.
    XcsNotStored,
}

impl ProtocolError {
    /// Whether a refusal took its request's number, as an answer does: the
    /// session took the request and refused what it asks. The refusals of
    /// a request the session could not take (a bad frame, another protocol
    /// version, no session, a wrong number) leave the count as it was. The
    /// device counts so and a host must count the same.
    pub fn took_number(&self) -> bool {
        !matches!(
            self,
            ProtocolError::Frame(_)
                | ProtocolError::Version { .. }
                | ProtocolError::NoSession
                | ProtocolError::Sequence { .. }
        )
    }
}
