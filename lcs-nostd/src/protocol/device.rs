//! The device side of the link: it owns the controller and answers frames.
//!
//! The typed layer never panics: every request gets exactly one response, a
//! refused request changes nothing but the count, and a bad frame is
//! answered with an error carrying sequence number [`UNKNOWN_SEQ`], which no
//! request carries (see [`super::seq`]). Every count that a frame can move
//! is checked arithmetic.
//!
//! **Retries are idempotent.** The device keeps the reply to the last
//! request it took, with that request's number and the CRC-32 of its frame
//! (which covers the number and the body). When the same request comes
//! again under the same number (the host resending because the reply was
//! lost or damaged), the device sends that reply again and does not run the
//! request twice: a `Step` does not draw again, a `Settle` does not learn
//! twice, a `SaveRules` does not write again. Only the immediately repeated
//! number is replayed; any other old or future number, or another request
//! under the repeated number, is refused as [`ProtocolError::Sequence`].
//!
//! A request refused for what it asks (a chunk out of order, invalid
//! parameters, a store that fails) takes its number like one that ran, and
//! its refusal is replayed the same way: so every reply's number names one
//! request, and a late copy of a refusal cannot be taken for the answer to
//! the request after it. Only a request the session cannot take (no
//! `Hello` yet, a wrong number, a bad frame) leaves the count as it was.
//!
//! What a reply reads, rather than makes, is not kept but read again: a
//! `SnapshotChunk`'s bytes from the transfer buffer, `Stats` from the
//! controller (nothing has run since), so the kept reply costs the RAM of a
//! [`Trace`] and a few bytes.
//!
//! ```
//! use lcs_nostd::protocol::{encode, Decoder, Device, Envelope, Request, Response, MAX_FRAME, PROTOCOL_VERSION};
//! use lcs_nostd::{Params, I16F16};
//!
//! let mut device: Device<I16F16, 16> = Device::new(Params::default(), 1, "doc").unwrap();
//! let mut buf = [0u8; MAX_FRAME];
//! let hello = encode(&Envelope { seq: 0, body: Request::Hello { version: PROTOCOL_VERSION } }, &mut buf).unwrap();
//! let mut replies = Decoder::new();
//! let mut answer = None;
//! device.receive(hello, |frame| replies.feed::<Response>(frame, |r| answer = Some(r)));
//! assert!(matches!(answer, Some(Ok(Envelope { seq: 0, body: Response::Hello(_) }))));
//! ```
//!
//! A device keeps its rules across power loss in a [`Persist`] store that
//! its firmware lends it (a [`RuleStore`] on the
//! board's flash, apart from the device so that the device's static stays
//! all zero bytes): [`Device::load_rules`] restores the newest copy (at
//! boot), [`Request::SaveRules`] and [`Request::LoadRules`] save and
//! restore on request ([`Device::receive_observed`]), and
//! [`Device::autosave`] saves every so many learning settles. Both pass
//! the rules one node at a time through the device's transfer buffer.
//! [`Device::receive`] lends [`NoStorage`], which refuses both requests
//! with [`StoreError::NoStorage`](crate::storage::StoreError::NoStorage).
//!
// The rule store needs the `storage` feature; without it the link goes to
// the storage module, which says so.
#![cfg_attr(feature = "storage", doc = "[`RuleStore`]: crate::storage::RuleStore")]
#![cfg_attr(not(feature = "storage"), doc = "[`RuleStore`]: crate::storage")]

use super::frame::{encode, Decoder, Envelope, FrameError, MAX_FRAME};
use super::message::{DeviceInfo, ProtocolError, Request, Response, CHUNK, PROTOCOL_VERSION};
use super::seq::next_seq;
pub use super::seq::UNKNOWN_SEQ;
use super::stored::StoredRules;
use crate::error::Error;
use crate::params::Params;
use crate::robot::{
    Controller, Hierarchy, Inputs, Node, NodeMap, Plan, Trace, Wiring, XcsSetup, RULES_PER_SYSTEM,
    SNAPSHOT_BYTES,
};
use crate::storage::{NoStorage, Persist};
use crate::strength::Strength;

/// A failed autosave is tried again after this share of its period: soon,
/// since the rules learned since the last good save are at stake, but not
/// at once, since a flash that fails may take its time again.
pub const AUTOSAVE_RETRY_SHARE: u32 = 20;

/// A transfer in progress.
///
/// `repr(u8)`: the tag is a byte and `Idle` is 0, so a vacant device is all
/// zero bytes ([`DeviceSlot`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Transfer {
    Idle,
    Download {
        len: u16,
    },
    /// An XCS node's population, read where it lies (its size cannot
    /// change while the download lasts: any other request ends it).
    XcsDownload {
        node: Node,
    },
    Upload {
        node: Node,
        len: u16,
        crc: u32,
        received: u16,
        next: u16,
    },
}

/// The reply to the request that ran last, as far as it cannot be read
/// again: a [`Response`] without the bytes a `Chunk` and a `Stats` carry.
///
/// `repr(u8)`: `Nothing` is 0, so a vacant device is all zero bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(u8)]
enum Replay {
    /// No request was taken in this session yet.
    Nothing,
    /// [`Response::Done`].
    Done,
    /// [`Response::Trace`].
    Trace(Trace),
    /// [`Response::Stats`], read again.
    Stats,
    /// [`Response::Snapshot`].
    Snapshot { len: u16, crc: u32, chunks: u16 },
    /// [`Response::XcsSnapshot`].
    XcsSnapshot { classifiers: u16, crc: u32 },
    /// [`Response::Chunk`], its bytes read again from the buffer.
    Chunk { index: u16 },
    /// [`Response::Saved`].
    Saved,
    /// [`Response::Loaded`].
    Loaded { found: bool },
    /// [`Response::Error`].
    Refused(ProtocolError),
}

impl Replay {
    /// What of `response` to keep (a `Hello` is run again instead).
    fn of(response: &Response) -> Self {
        match response {
            Response::Done => Replay::Done,
            Response::Trace(trace) => Replay::Trace(*trace),
            Response::Stats { .. } => Replay::Stats,
            &Response::Snapshot { len, crc, chunks } => Replay::Snapshot { len, crc, chunks },
            &Response::XcsSnapshot { classifiers, crc } => Replay::XcsSnapshot { classifiers, crc },
            &Response::Chunk { index, .. } => Replay::Chunk { index },
            Response::Saved => Replay::Saved,
            &Response::Loaded { found } => Replay::Loaded { found },
            &Response::Error(error) => Replay::Refused(error),
            Response::Hello(_) => Replay::Nothing,
        }
    }
}

/// The last request taken: its number, its frame's CRC-32, its reply.
#[derive(Clone, Copy, Debug)]
struct Answered {
    seq: u16,
    crc: u32,
    reply: Replay,
}

impl Answered {
    /// None yet: all zero bytes.
    const NONE: Self = Self {
        seq: 0,
        crc: 0,
        reply: Replay::Nothing,
    };
}

/// The device: the robot's hierarchy of `N` classifiers per system, by
/// default the robot's ([`RULES_PER_SYSTEM`]), of which up to `K` nodes (by
/// default none) may run Wilson's XCS in `X` slots each, as a host's
/// [`Request::Configure`] asks ([`XcsHierarchy`](crate::robot::XcsHierarchy)'s
/// sizes, for a host that trains XCS nodes on the device).
pub struct Device<
    S: Strength,
    const N: usize = RULES_PER_SYSTEM,
    const X: usize = 0,
    const K: usize = 0,
> {
    decoder: Decoder,
    /// Apart from the decoder, so that the decoder feeds it frames through
    /// a borrow of its own, with no copy of the decoder on the stack.
    core: Core<S, N, X, K>,
}

/// What answers the frames: the controller, the session, the transfer.
struct Core<S: Strength, const N: usize, const X: usize, const K: usize> {
    /// Holds the parameters too ([`Hierarchy::params`]).
    robot: Hierarchy<S, N, X, K>,
    inputs: Inputs,
    wiring: Wiring,
    /// The nodes on XCS; [`XcsSetup::VACANT`] only while vacant.
    xcs: XcsSetup,
    /// The last seed given, to rebuild for other inputs or wiring on a load.
    seed: u64,
    plan: Plan,
    next_seq: Option<u16>,
    /// What a resent request gets again.
    answered: Answered,
    transfer: Transfer,
    /// Learning settles since the last save that succeeded.
    unsaved: u32,
    /// The `unsaved` count at which an autosave that failed is tried
    /// again; 0 when none failed since the last save.
    retry_at: u32,
    /// Saves that failed since boot, requested or automatic: reported
    /// with `Stats`, so the host learns of an autosave that failed.
    failed_saves: u32,
    /// One node's rule base: a download, an upload, a save or a load.
    buffer: [u8; SNAPSHOT_BYTES],
    /// `None` only while vacant ([`DeviceSlot`]), so that it is all zero bytes.
    build: Option<&'static str>,
}

/// Room for a [`Device`] in a static, all zero bytes, so it lands in `.bss`
/// and costs no flash; [`DeviceSlot::start`] builds the device in it, in
/// place. A firmware whose RAM holds the device only once (16 KiB on the
/// micro:bit) cannot build it on the stack and move it there, as
/// [`Device::new`] does.
///
/// ```
/// use lcs_nostd::protocol::DeviceSlot;
/// use lcs_nostd::robot::{robot_params, Node};
/// use lcs_nostd::I16F16;
///
/// static mut SLOT: DeviceSlot<I16F16> = DeviceSlot::new();
/// # fn main() -> Result<(), lcs_nostd::Error> {
/// // A firmware takes the one reference to SLOT once, at boot.
/// let slot = unsafe { &mut *core::ptr::addr_of_mut!(SLOT) };
/// let device = slot.start(robot_params(), 1, "example")?;
/// assert_eq!(device.controller().rules()[Node::Chase].classifiers.len(), 32);
/// # Ok(())
/// # }
/// ```
pub struct DeviceSlot<
    S: Strength,
    const N: usize = RULES_PER_SYSTEM,
    const X: usize = 0,
    const K: usize = 0,
> {
    device: Device<S, N, X, K>,
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> DeviceSlot<S, N, X, K> {
    /// An empty slot.
    pub const fn new() -> Self {
        Self {
            device: Device {
                decoder: Decoder::new(),
                core: Core {
                    robot: Hierarchy::vacant(),
                    inputs: Inputs::Needed,
                    wiring: Wiring::Raw,
                    xcs: XcsSetup::VACANT,
                    seed: 0,
                    plan: Plan::FROZEN,
                    next_seq: None,
                    answered: Answered::NONE,
                    transfer: Transfer::Idle,
                    unsaved: 0,
                    retry_at: 0,
                    failed_saves: 0,
                    buffer: [0; SNAPSHOT_BYTES],
                    build: None,
                },
            },
        }
    }

    /// Builds in the slot what [`Device::new`] returns, and lends it; a
    /// second call starts it afresh.
    ///
    /// # Errors
    ///
    /// As [`Device::new`]; a device started before stays as it was.
    pub fn start(
        &mut self,
        params: Params,
        seed: u64,
        build: &'static str,
    ) -> Result<&mut Device<S, N, X, K>, Error> {
        let Device { decoder, core } = &mut self.device;
        let layout = (Inputs::default(), Wiring::default(), XcsSetup::NONE);
        core.rebuild(params, seed, layout)?;
        // What `rebuild` leaves alone: the session, and what is unsaved.
        core.unsaved = 0;
        core.retry_at = 0;
        core.failed_saves = 0;
        core.next_seq = None;
        core.answered = Answered::NONE;
        core.build = Some(build);
        *decoder = Decoder::new();
        Ok(&mut self.device)
    }
}

/// The device in it, vacant or not.
impl<S: Strength, const N: usize, const X: usize, const K: usize> core::fmt::Debug
    for DeviceSlot<S, N, X, K>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DeviceSlot")
            .field("device", &self.device)
            .finish()
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Default
    for DeviceSlot<S, N, X, K>
{
    fn default() -> Self {
        Self::new()
    }
}

/// The session and the configuration; the rules and the buffer are left out.
impl<S: Strength, const N: usize, const X: usize, const K: usize> core::fmt::Debug
    for Device<S, N, X, K>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let core = &self.core;
        f.debug_struct("Device")
            .field("build", &core.build)
            .field("params", core.robot.params())
            .field("inputs", &core.inputs)
            .field("wiring", &core.wiring)
            .field("plan", &core.plan)
            .field("next_seq", &core.next_seq)
            .field("answered", &core.answered)
            .field("transfer", &core.transfer)
            .field("unsaved", &core.unsaved)
            .field("failed_saves", &core.failed_saves)
            .finish_non_exhaustive()
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Device<S, N, X, K> {
    /// A device whose controller is seeded by `seed`, level 1 reading the
    /// fields it needs, the lists wired raw (a host's `Configure` may change that); `build` names
    /// the firmware.
    ///
    /// # Errors
    ///
    /// What [`Hierarchy::new`] refuses: parameters out of range or not
    /// representable in `S` ([`Error::Param`]).
    pub fn new(params: Params, seed: u64, build: &'static str) -> Result<Self, Error> {
        let mut slot = DeviceSlot::new();
        slot.start(params, seed, build)?;
        Ok(slot.device)
    }

    /// The controller, for inspection.
    pub fn controller(&self) -> &Hierarchy<S, N, X, K> {
        &self.core.robot
    }

    /// Learning settles since the last save that succeeded.
    pub fn unsaved(&self) -> u32 {
        self.core.unsaved
    }

    /// Feeds received bytes; `send` gets each response frame. The device
    /// has no storage here: `SaveRules` and `LoadRules` are refused.
    pub fn receive(&mut self, input: &[u8], send: impl FnMut(&[u8])) {
        self.receive_observed(input, &mut NoStorage, send, |_| {});
    }

    /// [`Device::receive`] keeping the rules in `store`, and `observe`
    /// sees each response before it is sent (for a firmware's log).
    pub fn receive_observed(
        &mut self,
        input: &[u8],
        store: &mut dyn Persist,
        mut send: impl FnMut(&[u8]),
        mut observe: impl FnMut(&Envelope<Response>),
    ) {
        let core = &mut self.core;
        self.decoder.feed_with_crc::<Request>(input, |frame| {
            let reply = core.answer(frame, store);
            observe(&reply);
            let mut buf = [0u8; MAX_FRAME];
            // Every response fits a frame; if one ever did not, say so instead.
            match encode(&reply, &mut buf) {
                Ok(bytes) => send(bytes),
                Err(e) => {
                    let mut fallback = reply;
                    fallback.body = Response::Error(ProtocolError::Frame(e));
                    if let Ok(bytes) = encode(&fallback, &mut buf) {
                        send(bytes);
                    }
                }
            }
        });
    }

    /// Writes the five rule bases to `store` as its newest copy, one node
    /// at a time through the transfer buffer (a transfer under way ends).
    ///
    /// # Errors
    ///
    /// [`ProtocolError::Storage`] with the store's refusal; the previous
    /// copy then stays the newest.
    pub fn save_rules(&mut self, store: &mut dyn Persist) -> Result<(), ProtocolError> {
        self.core.save_rules(store)
    }

    /// Restores `store`'s newest copy, every node or none, rebuilding the
    /// hierarchy for the inputs and wiring its rules were made for; `false` when the
    /// store holds none. A firmware calls it at boot. A transfer under way
    /// ends.
    ///
    /// # Errors
    ///
    /// [`ProtocolError::Storage`] with the store's refusal; the rules are
    /// then unchanged, or fresh (as [`Request::Reset`] makes them) if the
    /// flash failed between checking the copy and restoring it.
    pub fn load_rules(&mut self, store: &mut dyn Persist) -> Result<bool, ProtocolError> {
        self.core.load_rules(store)
    }

    /// Saves to `store` when at least `period` learning settles happened
    /// since the last save that succeeded (`period` 0: never), and says how
    /// it went; `None` when it was not time. A failed save is tried again
    /// after a twentieth of `period` more settles ([`AUTOSAVE_RETRY_SHARE`]),
    /// not a whole period, and counted in the `failed_saves` of
    /// [`Response::Stats`].
    pub fn autosave(
        &mut self,
        period: u32,
        store: &mut dyn Persist,
    ) -> Option<Result<(), ProtocolError>> {
        let core = &mut self.core;
        // XCS nodes' rules are not kept ([`ProtocolError::XcsNotStored`]).
        if period == 0 || core.unsaved < period.max(core.retry_at) || !core.xcs.nodes.is_empty() {
            return None;
        }
        let saved = core.save_rules(store);
        if saved.is_err() {
            let retry = (period / AUTOSAVE_RETRY_SHARE).max(1);
            core.retry_at = core.unsaved.saturating_add(retry);
        }
        Some(saved)
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Core<S, N, X, K> {
    /// The reply to one frame: the request in it and its CRC-32, or why
    /// it made none.
    fn answer(
        &mut self,
        frame: Result<(Envelope<Request>, u32), FrameError>,
        store: &mut dyn Persist,
    ) -> Envelope<Response> {
        let refuse = |seq, e| Envelope {
            seq,
            body: Response::Error(e),
        };
        let (request, crc) = match frame {
            Ok(frame) => frame,
            Err(e) => return refuse(UNKNOWN_SEQ, ProtocolError::Frame(e)),
        };
        let seq = request.seq;
        // Its answer could not be told from a bad-frame reply.
        if seq == UNKNOWN_SEQ {
            let expected = self.next_seq.unwrap_or(0);
            return refuse(seq, ProtocolError::Sequence { expected });
        }
        if let Request::Hello { version } = request.body {
            if version != PROTOCOL_VERSION {
                return refuse(
                    seq,
                    ProtocolError::Version {
                        device: PROTOCOL_VERSION,
                    },
                );
            }
            // A resent Hello runs again: it reopens the same session.
            self.next_seq = Some(next_seq(seq));
            self.answered = Answered::NONE;
            self.transfer = Transfer::Idle;
            return Envelope {
                seq,
                body: Response::Hello(self.info()),
            };
        }
        match self.next_seq {
            None => return refuse(seq, ProtocolError::NoSession),
            Some(expected) if expected != seq => {
                let body = self
                    .replay(seq, crc)
                    .unwrap_or(Response::Error(ProtocolError::Sequence { expected }));
                return Envelope { seq, body };
            }
            Some(_) => {}
        }
        let body = self
            .handle(request.body, store)
            .unwrap_or_else(Response::Error);
        self.next_seq = Some(next_seq(seq));
        self.answered = Answered {
            seq,
            crc,
            reply: Replay::of(&body),
        };
        Envelope { seq, body }
    }

    /// The reply again, if the request numbered `seq` whose frame has
    /// CRC-32 `crc` is the one taken last.
    fn replay(&self, seq: u16, crc: u32) -> Option<Response> {
        let Answered {
            seq: last,
            crc: ran,
            reply,
        } = self.answered;
        if last != seq || ran != crc {
            return None;
        }
        Some(match reply {
            Replay::Nothing => return None,
            Replay::Done => Response::Done,
            Replay::Trace(trace) => Response::Trace(trace),
            Replay::Stats => self.stats(),
            Replay::Snapshot { len, crc, chunks } => Response::Snapshot { len, crc, chunks },
            Replay::XcsSnapshot { classifiers, crc } => Response::XcsSnapshot { classifiers, crc },
            // The buffer holds the download until another request ends it.
            Replay::Chunk { index } => self.snapshot_chunk(index).unwrap_or_else(Response::Error),
            Replay::Saved => Response::Saved,
            Replay::Loaded { found } => Response::Loaded { found },
            Replay::Refused(error) => Response::Error(error),
        })
    }

    fn stats(&self) -> Response {
        Response::Stats {
            nodes: self.robot.stats(),
            failed_saves: self.failed_saves,
        }
    }

    fn info(&self) -> DeviceInfo {
        let mut numeric = heapless::String::new();
        let mut build = heapless::String::new();
        // Names longer than the fields are cut, not refused.
        for c in S::NAME.chars() {
            if numeric.push(c).is_err() {
                break;
            }
        }
        for c in self.build.unwrap_or_default().chars() {
            if build.push(c).is_err() {
                break;
            }
        }
        DeviceInfo {
            version: PROTOCOL_VERSION,
            numeric,
            capacities: NodeMap::splat(N as u16),
            xcs_nodes: K as u8,
            xcs_slots: X as u16,
            build,
        }
    }

    /// A fresh controller, its nodes on XCS as `xcs` says; on refusal the
    /// old one stays.
    fn rebuild(
        &mut self,
        params: Params,
        seed: u64,
        (inputs, wiring, xcs): (Inputs, Wiring, XcsSetup),
    ) -> Result<(), Error> {
        // Every refusal before the hierarchy changes: XCS's, then the
        // parameters' (`reset` checks them first).
        let layout = (inputs, wiring, params.memory, xcs.pass_through);
        let params_at = |node| xcs.params_at(node);
        Hierarchy::<S, N, X, K>::check_xcs(xcs.nodes, &params_at, layout)?;
        self.robot.reset(params, seed, inputs, wiring)?;
        if !xcs.nodes.is_empty() {
            self.robot
                .use_xcs_with(xcs.nodes, params_at, xcs.pass_through, seed)?;
            self.robot.xcs_payoff(xcs.payoff);
        }
        self.inputs = inputs;
        self.wiring = wiring;
        self.xcs = xcs;
        self.seed = seed;
        self.plan = Plan::FROZEN;
        self.transfer = Transfer::Idle;
        Ok(())
    }

    fn handle(
        &mut self,
        request: Request,
        store: &mut dyn Persist,
    ) -> Result<Response, ProtocolError> {
        let engine = ProtocolError::Engine;
        // An XCS population is read where it lies, so only its chunks may
        // come between its begin and its last chunk.
        if matches!(self.transfer, Transfer::XcsDownload { .. })
            && !matches!(request, Request::SnapshotChunk { .. })
        {
            self.transfer = Transfer::Idle;
        }
        Ok(match request {
            Request::Hello { .. } => unreachable_hello(),
            Request::Reset { seed } => {
                let layout = (self.inputs, self.wiring, self.xcs);
                self.rebuild(*self.robot.params(), seed, layout)
                    .map_err(engine)?;
                Response::Done
            }
            Request::Configure {
                seed,
                params,
                inputs,
                wiring,
                xcs,
            } => {
                self.rebuild(params, seed, (inputs, wiring, xcs))
                    .map_err(engine)?;
                Response::Done
            }
            Request::Reseed { seed } => {
                self.robot.reseed(seed);
                self.seed = seed;
                Response::Done
            }
            Request::SetPlan(plan) => {
                self.plan = plan;
                Response::Done
            }
            Request::Step(percept) => {
                Response::Trace(self.robot.decide(&percept, &self.plan).map_err(engine)?)
            }
            Request::Settle { rewards } => {
                self.robot.settle(&rewards.map(S::from_f32));
                if !self.plan.learning.is_empty() {
                    self.unsaved = self.unsaved.saturating_add(1);
                }
                Response::Done
            }
            Request::EndEpisode => {
                self.robot.end_episode();
                Response::Done
            }
            Request::Stats => self.stats(),
            Request::SnapshotBegin { node } => self.snapshot_begin(node)?,
            Request::XcsSnapshotBegin { node } => self.xcs_snapshot_begin(node)?,
            Request::SnapshotChunk { index } => self.snapshot_chunk(index)?,
            Request::RestoreBegin { node, len, crc } => self.restore_begin(node, len, crc)?,
            Request::RestoreChunk { index, data } => self.restore_chunk(index, data)?,
            Request::RestoreCommit => self.restore_commit()?,
            Request::SaveRules => {
                self.save_rules(store)?;
                Response::Saved
            }
            Request::LoadRules => Response::Loaded {
                found: self.load_rules(store)?,
            },
        })
    }

    /// Refuses a save or a load while XCS runs a node: the store holds
    /// rule bases only.
    fn rule_bases_only(&self) -> Result<(), ProtocolError> {
        match self.xcs.nodes.is_empty() {
            true => Ok(()),
            false => Err(ProtocolError::XcsNotStored),
        }
    }

    fn save_rules(&mut self, store: &mut dyn Persist) -> Result<(), ProtocolError> {
        self.transfer = Transfer::Idle;
        self.rule_bases_only()?;
        let rules = StoredRules::new(&mut self.robot, self.seed);
        let saved = store.save(&rules, &mut self.buffer);
        match saved {
            Ok(()) => {
                self.unsaved = 0;
                self.retry_at = 0;
            }
            // What is unsaved stays unsaved, to be tried again.
            Err(_) => self.failed_saves = self.failed_saves.saturating_add(1),
        }
        saved.map_err(ProtocolError::Storage)
    }

    fn load_rules(&mut self, store: &mut dyn Persist) -> Result<bool, ProtocolError> {
        self.transfer = Transfer::Idle;
        self.rule_bases_only()?;
        let mut rules = StoredRules::new(&mut self.robot, self.seed);
        let loaded = store.load(&mut rules, &mut self.buffer);
        let (restored, layout) = (rules.restored, rules.layout());
        match loaded {
            Ok(found) => {
                if let (true, Some((inputs, wiring))) = (found, layout) {
                    self.inputs = inputs;
                    self.wiring = wiring;
                    self.unsaved = 0;
                    self.retry_at = 0;
                }
                Ok(found)
            }
            Err(error) => {
                if restored {
                    // Part of a copy is no state to run: fresh rules instead.
                    self.robot
                        .reset(*self.robot.params(), self.seed, self.inputs, self.wiring)
                        .map_err(ProtocolError::Engine)?;
                }
                Err(ProtocolError::Storage(error))
            }
        }
    }

    /// Starts a download of `node`'s rule base into the buffer.
    fn snapshot_begin(&mut self, node: u8) -> Result<Response, ProtocolError> {
        let node = node_of(node)?;
        let len = self
            .robot
            .snapshot_node(node, &mut self.buffer)
            .map_err(|_| ProtocolError::TooLarge)?;
        let bytes = self.buffer.get(..len).ok_or(ProtocolError::TooLarge)?;
        let crc = super::crc32(bytes);
        let len = u16::try_from(len).map_err(|_| ProtocolError::TooLarge)?;
        self.transfer = Transfer::Download { len };
        Ok(Response::Snapshot {
            len,
            crc,
            chunks: len.div_ceil(CHUNK as u16),
        })
    }

    /// Starts a download of the population of `node`'s XCS learner: its
    /// macro-classifiers are counted and hashed as chunks would carry them.
    fn xcs_snapshot_begin(&mut self, node: u8) -> Result<Response, ProtocolError> {
        let node = node_of(node)?;
        let learner = self.robot.xcs_node(node).ok_or(ProtocolError::NotXcs)?;
        let mut crc = crate::checksum::Crc32::new();
        let mut buf = [0u8; CHUNK];
        for classifier in learner.learner().classifiers() {
            crc.update(encode_classifier(classifier, &mut buf)?);
        }
        let classifiers = u16::try_from(learner.learner().classifiers().len())
            .map_err(|_| ProtocolError::TooLarge)?;
        self.transfer = Transfer::XcsDownload { node };
        Ok(Response::XcsSnapshot {
            classifiers,
            crc: crc.finish(),
        })
    }

    /// Chunk `index` of the download under way.
    fn snapshot_chunk(&self, index: u16) -> Result<Response, ProtocolError> {
        let len = match self.transfer {
            Transfer::Download { len } => len,
            Transfer::XcsDownload { node } => {
                let classifier = self
                    .robot
                    .xcs_node(node)
                    .and_then(|x| x.learner().classifiers().get(usize::from(index)))
                    .ok_or(ProtocolError::Transfer)?;
                let mut buf = [0u8; CHUNK];
                let bytes = encode_classifier(classifier, &mut buf)?;
                let data = heapless::Vec::from_slice(bytes).map_err(|_| ProtocolError::TooLarge)?;
                return Ok(Response::Chunk { index, data });
            }
            _ => return Err(ProtocolError::Transfer),
        };
        let start = usize::from(index)
            .checked_mul(CHUNK)
            .filter(|&start| start < usize::from(len))
            .ok_or(ProtocolError::Transfer)?;
        let end = start.saturating_add(CHUNK).min(usize::from(len));
        let bytes = self.buffer.get(start..end).ok_or(ProtocolError::Transfer)?;
        let data = heapless::Vec::from_slice(bytes).map_err(|_| ProtocolError::TooLarge)?;
        Ok(Response::Chunk { index, data })
    }

    /// Starts an upload of `len` bytes with CRC-32 `crc` for `node`.
    fn restore_begin(&mut self, node: u8, len: u16, crc: u32) -> Result<Response, ProtocolError> {
        let node = node_of(node)?;
        if usize::from(len) > SNAPSHOT_BYTES {
            return Err(ProtocolError::TooLarge);
        }
        self.transfer = Transfer::Upload {
            node,
            len,
            crc,
            received: 0,
            next: 0,
        };
        Ok(Response::Done)
    }

    /// The next chunk of the upload under way.
    fn restore_chunk(
        &mut self,
        index: u16,
        data: heapless::Vec<u8, CHUNK>,
    ) -> Result<Response, ProtocolError> {
        let Transfer::Upload {
            node,
            len,
            crc,
            received,
            next,
        } = self.transfer
        else {
            return Err(ProtocolError::Transfer);
        };
        // An empty chunk moves nothing but the chunk count; refused,
        // it cannot run that count out.
        if data.is_empty() {
            return Err(ProtocolError::EmptyChunk);
        }
        if index != next {
            return Err(ProtocolError::Transfer);
        }
        let end = usize::from(received)
            .checked_add(data.len())
            .filter(|&end| end <= usize::from(len))
            .ok_or(ProtocolError::Transfer)?;
        let slot = self
            .buffer
            .get_mut(usize::from(received)..end)
            .ok_or(ProtocolError::Transfer)?;
        slot.copy_from_slice(&data);
        self.transfer = Transfer::Upload {
            node,
            len,
            crc,
            received: u16::try_from(end).map_err(|_| ProtocolError::Transfer)?,
            next: next.checked_add(1).ok_or(ProtocolError::Transfer)?,
        };
        Ok(Response::Done)
    }

    /// Checks the upload and swaps it in; the old rules stay on any error.
    fn restore_commit(&mut self) -> Result<Response, ProtocolError> {
        let Transfer::Upload {
            node,
            len,
            crc,
            received,
            ..
        } = self.transfer
        else {
            return Err(ProtocolError::Transfer);
        };
        self.transfer = Transfer::Idle;
        let bytes = self
            .buffer
            .get(..usize::from(received))
            .ok_or(ProtocolError::Checksum)?;
        if received != len || super::crc32(bytes) != crc {
            return Err(ProtocolError::Checksum);
        }
        self.robot
            .restore_node(node, bytes)
            .map_err(ProtocolError::Engine)?;
        Ok(Response::Done)
    }
}

/// `classifier` as a chunk of an XCS download carries it.
fn encode_classifier<'b, S: Strength>(
    classifier: &crate::xcs::XcsClassifier<S>,
    buf: &'b mut [u8; CHUNK],
) -> Result<&'b [u8], ProtocolError> {
    postcard::to_slice(classifier, buf)
        .map(|bytes| &*bytes)
        .map_err(|_| ProtocolError::TooLarge)
}

/// `Hello` is answered before dispatch.
fn unreachable_hello() -> Response {
    Response::Error(ProtocolError::NoSession)
}

fn node_of(index: u8) -> Result<Node, ProtocolError> {
    Node::from_index(index.into()).ok_or(ProtocolError::Node)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Direction, NodeSet, Percept, WIDEST_BITS};
    use crate::storage::StoreError;
    use crate::I16F16;
    use serde::Serialize;

    type Small = Device<I16F16, 8>;

    /// The device's one reply to a frame holding `body` (a [`Request`], or
    /// any bytes that postcard writes as they are).
    fn ask<const N: usize, const X: usize, const K: usize>(
        device: &mut Device<I16F16, N, X, K>,
        seq: u16,
        body: impl Serialize,
    ) -> Envelope<Response> {
        let mut buf = [0u8; MAX_FRAME];
        let frame = encode(&Envelope { seq, body }, &mut buf).unwrap();
        let mut replies = Decoder::new();
        let mut got = std::vec::Vec::new();
        device.receive(frame, |bytes| {
            replies.feed::<Response>(bytes, |r| got.push(r.unwrap()))
        });
        assert_eq!(got.len(), 1, "{got:?}");
        got.remove(0)
    }

    /// The largest rule base of the robot's capacity and widths, in every
    /// strength type, fits the buffer.
    #[test]
    fn the_largest_rule_base_fits_the_snapshot_buffer() {
        fn largest<S: Strength>(strength: S) -> usize {
            let all = (1u32 << WIDEST_BITS) - 1;
            let widest = crate::Ternary {
                care: all,
                value: all,
            };
            let rule = crate::Classifier {
                conditions: [widest; crate::MAX_CONDITIONS],
                action: widest,
                strength,
            };
            let rules = crate::RuleBase::<S, RULES_PER_SYSTEM> {
                shape: crate::Shape::with_conditions(2, WIDEST_BITS, WIDEST_BITS).unwrap(),
                classifiers: core::iter::repeat_n(rule, RULES_PER_SYSTEM).collect(),
            };
            postcard::to_allocvec(&rules).unwrap().len()
        }
        let sizes = [
            largest(I16F16::MIN),
            largest(crate::I20F12::MIN),
            largest(f32::MIN),
            largest(f64::MIN),
        ];
        assert!(sizes.iter().all(|&n| n <= SNAPSHOT_BYTES), "{sizes:?}");
        assert_eq!(sizes[3], SNAPSHOT_BYTES - 2, "the bound is tight for f64");
    }

    /// A device whose session is open, request 0 (the `Hello`) answered.
    fn session() -> Small {
        let mut d = Small::new(Params::default(), 1, "test").unwrap();
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
        };
        assert!(matches!(ask(&mut d, 0, hello).body, Response::Hello(_)));
        d
    }

    #[test]
    fn a_refusal_takes_its_number_exactly_when_took_number_says() {
        let mut d = session();
        // Taken by the session, refused for what it asks: the count moves on.
        let refused = ask(&mut d, 1, Request::SnapshotChunk { index: 0 }).body;
        assert_eq!(refused, Response::Error(ProtocolError::Transfer));
        assert!(ProtocolError::Transfer.took_number());
        assert_eq!(ask(&mut d, 2, Request::EndEpisode).body, Response::Done);
        // A wrong number: the count stays.
        let wrong = ask(&mut d, 9, Request::EndEpisode).body;
        assert_eq!(
            wrong,
            Response::Error(ProtocolError::Sequence { expected: 3 })
        );
        assert!(!ProtocolError::Sequence { expected: 3 }.took_number());
        // Another version: the count stays.
        let hello = Request::Hello {
            version: PROTOCOL_VERSION + 1,
        };
        let version = ask(&mut d, 3, hello).body;
        assert!(
            matches!(version, Response::Error(e @ ProtocolError::Version { .. }) if !e.took_number())
        );
        assert_eq!(ask(&mut d, 3, Request::EndEpisode).body, Response::Done);
        // No session yet.
        let mut fresh = Small::new(Params::default(), 1, "test").unwrap();
        let none = ask(&mut fresh, 0, Request::EndEpisode).body;
        assert_eq!(none, Response::Error(ProtocolError::NoSession));
        assert!(!ProtocolError::NoSession.took_number());
        assert!(!ProtocolError::Frame(FrameError::Malformed).took_number());
    }

    #[test]
    fn the_sequence_wraps_from_65534_to_0_and_unknown_seq_is_never_taken() {
        let mut d = Small::new(Params::default(), 1, "test").unwrap();
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
        };
        assert!(matches!(
            ask(&mut d, 65_533, hello.clone()).body,
            Response::Hello(_)
        ));
        assert_eq!(
            ask(&mut d, 65_534, Request::EndEpisode).body,
            Response::Done
        );
        let refused = Response::Error(ProtocolError::Sequence { expected: 0 });
        assert_eq!(ask(&mut d, UNKNOWN_SEQ, Request::EndEpisode).body, refused);
        assert_eq!(ask(&mut d, 0, Request::EndEpisode).body, Response::Done);
        // Not even a Hello may take the number of bad-frame replies.
        let refused = Response::Error(ProtocolError::Sequence { expected: 1 });
        assert_eq!(ask(&mut d, UNKNOWN_SEQ, hello).body, refused);
        assert_eq!(ask(&mut d, 1, Request::EndEpisode).body, Response::Done);
    }

    /// A percept for the replay tests.
    fn percept(object: u8) -> Request {
        Request::Step(Percept {
            object: Direction::wrapping(object),
            lair: Direction::W,
            obstacles: 0x24,
            emergency: object.is_multiple_of(3),
            lost: false,
        })
    }

    /// The device's reply to a `Step` of [`percept`]`(object)` numbered
    /// `seq`, which must be a trace.
    fn stepped(device: &mut Small, seq: u16, object: u8) -> Envelope<Response> {
        let reply = ask(device, seq, percept(object));
        assert!(matches!(reply.body, Response::Trace(_)), "{reply:?}");
        reply
    }

    /// Every node learning, from request 1 on.
    fn learning() -> Small {
        let mut d = session();
        let plan = Request::SetPlan(Plan::learning(&Node::ALL));
        assert_eq!(ask(&mut d, 1, plan).body, Response::Done);
        d
    }

    #[test]
    fn the_immediately_repeated_request_gets_its_reply_again_without_running_again() {
        let mut d = learning();
        let first = stepped(&mut d, 2, 3);
        assert_eq!(ask(&mut d, 2, percept(3)), first);
        assert_eq!(ask(&mut d, 2, percept(3)), first);
        let Response::Stats { nodes: stats, .. } = ask(&mut d, 3, Request::Stats).body else {
            panic!("no stats")
        };
        assert!(stats.values().iter().all(|s| s.steps == 1), "{stats:?}");
        // Read again, the same counters.
        assert!(
            matches!(ask(&mut d, 3, Request::Stats).body, Response::Stats { nodes, .. } if nodes == stats)
        );
        // A download's chunk comes again from the buffer.
        let begin = Request::SnapshotBegin { node: 0 };
        assert!(matches!(
            ask(&mut d, 4, begin).body,
            Response::Snapshot { .. }
        ));
        let chunk = ask(&mut d, 5, Request::SnapshotChunk { index: 0 });
        assert!(matches!(chunk.body, Response::Chunk { index: 0, .. }));
        assert_eq!(ask(&mut d, 5, Request::SnapshotChunk { index: 0 }), chunk);
        // And the count goes on from there.
        assert_eq!(ask(&mut d, 6, Request::EndEpisode).body, Response::Done);
    }

    #[test]
    fn any_other_old_or_future_number_is_refused_as_sequence() {
        let mut d = learning();
        stepped(&mut d, 2, 1);
        assert_eq!(ask(&mut d, 3, Request::EndEpisode).body, Response::Done);
        let refused = Response::Error(ProtocolError::Sequence { expected: 4 });
        for seq in [0, 1, 2, 5, 100, 65_534] {
            assert_eq!(ask(&mut d, seq, Request::EndEpisode).body, refused, "{seq}");
        }
        // The refusals took nothing: 3 is still the last, 4 the next.
        assert_eq!(ask(&mut d, 3, Request::EndEpisode).body, Response::Done);
        assert_eq!(ask(&mut d, 4, Request::EndEpisode).body, Response::Done);
    }

    #[test]
    fn another_request_under_the_repeated_number_is_refused() {
        let mut d = learning();
        stepped(&mut d, 2, 1);
        let refused = Response::Error(ProtocolError::Sequence { expected: 3 });
        assert_eq!(ask(&mut d, 2, percept(2)).body, refused);
        assert_eq!(ask(&mut d, 2, Request::EndEpisode).body, refused);
        // Neither ran: the step that did is still the one replayed.
        stepped(&mut d, 2, 1);
        let Response::Stats { nodes: stats, .. } = ask(&mut d, 3, Request::Stats).body else {
            panic!("no stats")
        };
        assert!(stats.values().iter().all(|s| s.steps == 1), "{stats:?}");
    }

    #[test]
    fn a_refused_request_takes_its_number_and_its_refusal_is_replayed() {
        let mut d = session();
        let bad = Request::SnapshotChunk { index: 0 };
        let refused = Response::Error(ProtocolError::Transfer);
        assert_eq!(ask(&mut d, 1, bad.clone()).body, refused);
        assert_eq!(ask(&mut d, 1, bad).body, refused);
        let sequence = Response::Error(ProtocolError::Sequence { expected: 2 });
        assert_eq!(ask(&mut d, 1, Request::EndEpisode).body, sequence);
        assert_eq!(ask(&mut d, 2, Request::EndEpisode).body, Response::Done);
    }

    #[test]
    fn steps_and_settles_sent_twice_learn_once() {
        let (mut twice, mut once) = (learning(), learning());
        let mut seq = 2;
        for cycle in 0..200u8 {
            let step = ask(&mut once, seq, percept(cycle));
            assert_eq!(ask(&mut twice, seq, percept(cycle)), step);
            assert_eq!(ask(&mut twice, seq, percept(cycle)), step, "cycle {cycle}");
            let settle = Request::Settle {
                rewards: NodeMap::splat(if cycle.is_multiple_of(4) {
                    -100.0
                } else {
                    100.0
                }),
            };
            assert_eq!(ask(&mut once, seq + 1, settle.clone()).body, Response::Done);
            assert_eq!(
                ask(&mut twice, seq + 1, settle.clone()).body,
                Response::Done
            );
            assert_eq!(ask(&mut twice, seq + 1, settle).body, Response::Done);
            seq += 2;
        }
        assert_eq!(twice.controller().rules(), once.controller().rules());
        assert_eq!(twice.controller().stats(), once.controller().stats());
        assert_eq!(twice.unsaved(), 200);
    }

    /// A store whose first `failing` saves fail with a flash error.
    struct Flaky {
        failing: u32,
        tried: u32,
    }

    impl Persist for Flaky {
        fn save(
            &mut self,
            _: &dyn crate::storage::NodeRules,
            _: &mut [u8],
        ) -> Result<(), StoreError> {
            self.tried += 1;
            if self.tried <= self.failing {
                Err(StoreError::Flash)
            } else {
                Ok(())
            }
        }

        fn load(
            &mut self,
            _: &mut dyn crate::storage::NodeRules,
            _: &mut [u8],
        ) -> Result<bool, StoreError> {
            Ok(false)
        }
    }

    #[test]
    fn a_failed_autosave_is_tried_again_soon() {
        let mut d = learning();
        let mut store = Flaky {
            failing: 2,
            tried: 0,
        };
        // (settles so far, saved) at every autosave, called after each
        // request as the link firmware does.
        let mut tries = std::vec::Vec::new();
        let mut seq = 2;
        for settles in 1..=150u8 {
            stepped(&mut d, seq, settles);
            let settle = Request::Settle {
                rewards: NodeMap::splat(100.0),
            };
            assert_eq!(ask(&mut d, seq + 1, settle).body, Response::Done);
            if let Some(saved) = d.autosave(100, &mut store) {
                tries.push((settles, saved.is_ok()));
            }
            seq += 2;
        }
        assert_eq!(tries, [(100, false), (105, false), (110, true)]);
        assert_eq!(d.unsaved(), 40);
        let stats = ask(&mut d, seq, Request::Stats).body;
        assert!(
            matches!(
                stats,
                Response::Stats {
                    failed_saves: 2,
                    ..
                }
            ),
            "{stats:?}"
        );
    }

    #[test]
    fn empty_restore_chunks_are_refused_without_moving_the_count() {
        let mut d = session();
        let begin = Request::RestoreBegin {
            node: 0,
            len: 4,
            crc: 0,
        };
        assert_eq!(ask(&mut d, 1, begin).body, Response::Done);
        let empty = |index| Request::RestoreChunk {
            index,
            data: heapless::Vec::new(),
        };
        for (seq, index) in [(2, 0), (3, 1), (4, u16::MAX)] {
            let refused = Response::Error(ProtocolError::EmptyChunk);
            assert_eq!(ask(&mut d, seq, empty(index)).body, refused);
        }
        let chunk = Request::RestoreChunk {
            index: 0,
            data: heapless::Vec::from_slice(&[1, 2]).unwrap(),
        };
        assert_eq!(ask(&mut d, 5, chunk).body, Response::Done);
        // Past the announced length.
        let long = Request::RestoreChunk {
            index: 1,
            data: heapless::Vec::from_slice(&[3, 4, 5]).unwrap(),
        };
        let refused = Response::Error(ProtocolError::Transfer);
        assert_eq!(ask(&mut d, 6, long).body, refused);
    }

    #[test]
    fn a_step_with_a_bearing_beyond_7_is_refused_as_malformed() {
        let mut d = session();
        // `Step`'s tag (5), then the percept's fields: object, lair,
        // obstacles, emergency, lost. As a tuple any object byte can be sent.
        let step = |object: u8| (5u8, object, 6u8, 0x11u8, true, false);
        let valid = Request::Step(Percept {
            object: Direction::SE,
            lair: Direction::W,
            obstacles: 0x11,
            emergency: true,
            lost: false,
        });
        assert_eq!(
            postcard::to_allocvec(&step(3)).unwrap(),
            postcard::to_allocvec(&valid).unwrap()
        );
        for object in [8, 9, u8::MAX] {
            let reply = ask(&mut d, 1, step(object));
            assert_eq!(reply.seq, UNKNOWN_SEQ);
            let malformed = Response::Error(ProtocolError::Frame(FrameError::Malformed));
            assert_eq!(reply.body, malformed, "object {object}");
        }
        // Nothing was taken: the next request is still number 1.
        assert!(matches!(ask(&mut d, 1, step(3)).body, Response::Trace(_)));
    }

    /// A device whose hierarchy may run two nodes on XCS, 64 slots each.
    type WithXcs = Device<I16F16, 8, 64, 2>;

    fn xcs_setup(nodes: &[Node]) -> XcsSetup {
        XcsSetup {
            nodes: NodeSet::of(nodes),
            params: crate::xcs::XcsParams {
                max_population: 100,
                ..crate::xcs::XcsParams::DEFAULT
            },
            ..XcsSetup::NONE
        }
    }

    fn configure(xcs: XcsSetup) -> Request {
        Request::Configure {
            seed: 5,
            params: Params::default(),
            inputs: Inputs::Needed,
            wiring: Wiring::Raw,
            xcs,
        }
    }

    /// `device`'s XCS download of `node`, as a host reassembles it.
    fn download_xcs<const N: usize, const X: usize, const K: usize>(
        device: &mut Device<I16F16, N, X, K>,
        seq: &mut u16,
        node: Node,
    ) -> std::vec::Vec<crate::xcs::XcsClassifier<I16F16>> {
        let mut next = || {
            *seq += 1;
            *seq
        };
        let begin = Request::XcsSnapshotBegin { node: node as u8 };
        let Response::XcsSnapshot { classifiers, crc } = ask(device, next(), begin).body else {
            panic!("no XCS snapshot");
        };
        let mut bytes = std::vec::Vec::new();
        let mut out = std::vec::Vec::new();
        for index in 0..classifiers {
            let Response::Chunk { index: i, data } =
                ask(device, next(), Request::SnapshotChunk { index }).body
            else {
                panic!("no chunk {index}");
            };
            assert_eq!(i, index);
            bytes.extend_from_slice(&data);
            out.push(postcard::from_bytes(&data).unwrap());
        }
        assert_eq!(crate::checksum::crc32(&bytes), crc);
        out
    }

    #[test]
    fn an_xcs_classifier_fits_a_chunk_in_every_strength_type() {
        fn widest<S: Strength>(value: S) -> usize {
            let mut classifier = crate::xcs::XcsClassifier::new(
                crate::Ternary {
                    care: u32::MAX,
                    value: u32::MAX,
                },
                u8::MAX,
                value,
                value,
                value,
                u32::MAX,
            );
            classifier.numerosity = u16::MAX;
            classifier.experience = u32::MAX;
            classifier.action_set_size = value;
            classifier.mutation = crate::xcs::mutation::MutationRates::new(u8::MAX, u8::MAX);
            encode_classifier(&classifier, &mut [0; CHUNK])
                .unwrap()
                .len()
        }
        assert!(widest(I16F16::MIN) <= CHUNK);
        assert!(widest(crate::I20F12::MIN) <= CHUNK);
        assert!(widest(f32::MIN) <= CHUNK);
        assert!(widest(f64::MIN) <= CHUNK);
    }

    #[test]
    fn a_device_runs_xcs_nodes_as_the_hierarchy_does_and_downloads_their_populations() {
        let mut d = WithXcs::new(Params::default(), 1, "test").unwrap();
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
        };
        let Response::Hello(info) = ask(&mut d, 0, hello).body else {
            panic!("no hello");
        };
        assert_eq!((info.xcs_nodes, info.xcs_slots), (2, 64));
        // AVOID with a P# of its own.
        let setup = XcsSetup {
            p_hash_at: NodeMap::from_fn(|node| (node == Node::Avoid).then_some(0.8)),
            ..xcs_setup(&[Node::Avoid, Node::Final])
        };
        assert_eq!(ask(&mut d, 1, configure(setup)).body, Response::Done);
        let plan = Plan::learning(&Node::ALL);
        assert_eq!(ask(&mut d, 2, Request::SetPlan(plan)).body, Response::Done);

        let mut local =
            Hierarchy::<I16F16, 8, 64, 2>::new(Params::default(), 5, Inputs::Needed, Wiring::Raw)
                .unwrap();
        local
            .use_xcs_with(setup.nodes, |n| setup.params_at(n), setup.pass_through, 5)
            .unwrap();
        let p_hash: Vec<f32> = d
            .controller()
            .xcs_nodes()
            .map(|x| x.learner().params().p_hash)
            .collect();
        assert_eq!(p_hash, [0.8, setup.params.p_hash]);
        let mut seq = 2;
        for cycle in 0..300u32 {
            let Request::Step(p) = percept(cycle as u8) else {
                unreachable!()
            };
            seq += 1;
            let Response::Trace(trace) = ask(&mut d, seq, Request::Step(p)).body else {
                panic!("no trace");
            };
            assert_eq!(trace, local.decide(&p, &plan).unwrap(), "cycle {cycle}");
            // Right now and then, so that both payoffs are seen.
            let reward = if cycle % 3 == 0 { 100.0 } else { -50.0 };
            let rewards = NodeMap::splat(reward);
            seq += 1;
            assert_eq!(
                ask(&mut d, seq, Request::Settle { rewards }).body,
                Response::Done
            );
            local.settle(&rewards.map(I16F16::from_f32));
        }
        for learner in local.xcs_nodes() {
            let downloaded = download_xcs(&mut d, &mut seq, learner.node());
            assert!(!downloaded.is_empty());
            assert_eq!(downloaded, learner.learner().classifiers());
        }
        assert_eq!(d.controller().stats(), local.stats());
    }

    #[test]
    fn the_widest_configure_fits_a_frame() {
        let mut setup = xcs_setup(&Node::ALL);
        setup.params.max_population = u32::MAX;
        setup.params.theta_ga = u32::MAX;
        setup.params.theta_del = u32::MAX;
        setup.params.theta_sub = u32::MAX;
        setup.p_hash_at = NodeMap::splat(Some(1.0));
        let Request::Configure {
            params,
            inputs,
            wiring,
            ..
        } = configure(setup)
        else {
            unreachable!()
        };
        let widest = Request::Configure {
            seed: u64::MAX,
            params: Params {
                ga_period: u32::MAX,
                ..params
            },
            inputs,
            wiring,
            xcs: setup,
        };
        let mut buf = [0u8; MAX_FRAME];
        let envelope = Envelope {
            seq: u16::MAX,
            body: widest,
        };
        assert!(encode(&envelope, &mut buf).is_ok());
    }

    #[test]
    fn xcs_requests_a_device_cannot_take_are_refused_and_change_nothing() {
        let mut d = WithXcs::new(Params::default(), 1, "test").unwrap();
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
        };
        assert!(matches!(ask(&mut d, 0, hello).body, Response::Hello(_)));
        assert_eq!(
            ask(&mut d, 1, configure(xcs_setup(&[Node::Avoid]))).body,
            Response::Done
        );
        // More nodes than the device holds; parameters XCS refuses.
        let three = xcs_setup(&[Node::Chase, Node::Avoid, Node::Final]);
        let capacity = Response::Error(ProtocolError::Engine(Error::Capacity));
        assert_eq!(ask(&mut d, 2, configure(three)).body, capacity);
        let mut bad = xcs_setup(&[Node::Final]);
        bad.params.beta = 2.0;
        assert!(matches!(
            ask(&mut d, 3, configure(bad)).body,
            Response::Error(ProtocolError::Engine(Error::Xcs(_)))
        ));
        let mut bad = xcs_setup(&[Node::Final]);
        bad.p_hash_at[Node::Final] = Some(f32::NAN);
        assert!(matches!(
            ask(&mut d, 4, configure(bad)).body,
            Response::Error(ProtocolError::Engine(Error::Xcs(_)))
        ));
        assert_eq!(d.controller().xcs_node_set(), NodeSet::of(&[Node::Avoid]));
        // A node XCS does not run; a save or load while XCS runs one.
        let chase = Request::XcsSnapshotBegin {
            node: Node::Chase as u8,
        };
        assert_eq!(
            ask(&mut d, 5, chase).body,
            Response::Error(ProtocolError::NotXcs)
        );
        let not_stored = Response::Error(ProtocolError::XcsNotStored);
        assert_eq!(ask(&mut d, 6, Request::SaveRules).body, not_stored);
        assert_eq!(ask(&mut d, 7, Request::LoadRules).body, not_stored);
        assert_eq!(d.autosave(1, &mut NoStorage), None);
        // Any other request ends an XCS download.
        let avoid = Request::XcsSnapshotBegin {
            node: Node::Avoid as u8,
        };
        assert!(matches!(
            ask(&mut d, 8, avoid).body,
            Response::XcsSnapshot { .. }
        ));
        assert!(matches!(
            ask(&mut d, 9, percept(1)).body,
            Response::Trace(_)
        ));
        let chunk = ask(&mut d, 10, Request::SnapshotChunk { index: 0 }).body;
        assert_eq!(chunk, Response::Error(ProtocolError::Transfer));
        // A device without XCS slots refuses any XCS node.
        let mut plain = session();
        let refused = ask(&mut plain, 1, configure(xcs_setup(&[Node::Final]))).body;
        assert_eq!(refused, capacity);
    }
}
