//! The device side of the link: it owns the controller and answers frames.
//!
//! The typed layer never panics: every request gets exactly one response, a
//! refused request changes nothing, and a bad frame is answered with an error
//! carrying sequence number [`UNKNOWN_SEQ`], which no request carries (see
//! [`super::seq`]). Every count that a frame can move is checked arithmetic.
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

use super::frame::{encode, Decoder, Envelope, FrameError, MAX_FRAME};
use super::message::{DeviceInfo, ProtocolError, Request, Response, CHUNK, PROTOCOL_VERSION};
use super::seq::next_seq;
pub use super::seq::UNKNOWN_SEQ;
use crate::error::Error;
use crate::params::Params;
use crate::robot::{Controller, Hierarchy, Inputs, Node, Plan, NODES, RULES_PER_SYSTEM};
use crate::strength::Strength;

/// Bytes of the snapshot buffer: one node's rule base at a time.
pub const SNAPSHOT_BYTES: usize = 2048;

/// A transfer in progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Transfer {
    Idle,
    Download {
        len: u16,
    },
    Upload {
        node: Node,
        len: u16,
        crc: u32,
        received: u16,
        next: u16,
    },
}

/// The device: the robot's hierarchy of `N` classifiers per system, by
/// default the robot's ([`RULES_PER_SYSTEM`]).
pub struct Device<S: Strength, const N: usize = RULES_PER_SYSTEM> {
    robot: Hierarchy<S, N, N, N, N, N>,
    params: Params,
    inputs: Inputs,
    plan: Plan,
    decoder: Decoder,
    next_seq: Option<u16>,
    transfer: Transfer,
    buffer: [u8; SNAPSHOT_BYTES],
    build: &'static str,
}

/// The session and the configuration; the rules and the buffer are left out.
impl<S: Strength, const N: usize> core::fmt::Debug for Device<S, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Device")
            .field("build", &self.build)
            .field("params", &self.params)
            .field("inputs", &self.inputs)
            .field("plan", &self.plan)
            .field("next_seq", &self.next_seq)
            .field("transfer", &self.transfer)
            .finish_non_exhaustive()
    }
}

impl<S: Strength, const N: usize> Device<S, N> {
    /// A device whose controller is seeded by `seed`, level 1 reading the
    /// fields it needs (a host's `Configure` may change that); `build` names
    /// the firmware.
    ///
    /// # Errors
    ///
    /// What [`Hierarchy::new`] refuses: parameters out of range or not
    /// representable in `S` ([`Error::Param`]).
    pub fn new(params: Params, seed: u64, build: &'static str) -> Result<Self, Error> {
        let inputs = Inputs::Needed;
        Ok(Self {
            robot: Hierarchy::new(params, seed, inputs)?,
            params,
            inputs,
            plan: Plan::FROZEN,
            decoder: Decoder::new(),
            next_seq: None,
            transfer: Transfer::Idle,
            buffer: [0; SNAPSHOT_BYTES],
            build,
        })
    }

    /// The controller, for inspection.
    pub fn controller(&self) -> &Hierarchy<S, N, N, N, N, N> {
        &self.robot
    }

    /// Feeds received bytes; `send` gets each response frame.
    pub fn receive(&mut self, input: &[u8], send: impl FnMut(&[u8])) {
        self.receive_observed(input, send, |_| {});
    }

    /// [`Device::receive`], and `observe` sees each response before it is
    /// sent (for a firmware's log).
    pub fn receive_observed(
        &mut self,
        input: &[u8],
        mut send: impl FnMut(&[u8]),
        mut observe: impl FnMut(&Envelope<Response>),
    ) {
        let mut decoder = core::mem::take(&mut self.decoder);
        decoder.feed::<Request>(input, |frame| {
            let reply = self.answer(frame);
            observe(&reply);
            let mut buf = [0u8; MAX_FRAME];
            // Every response fits a frame; if one ever did not, say so instead.
            match encode(&reply, &mut buf) {
                Ok(bytes) => send(bytes),
                Err(e) => {
                    let fallback = Envelope {
                        seq: reply.seq,
                        body: Response::Error(ProtocolError::Frame(e)),
                    };
                    if let Ok(bytes) = encode(&fallback, &mut buf) {
                        send(bytes);
                    }
                }
            }
        });
        self.decoder = decoder;
    }

    fn answer(&mut self, frame: Result<Envelope<Request>, FrameError>) -> Envelope<Response> {
        let refuse = |seq, e| Envelope {
            seq,
            body: Response::Error(e),
        };
        let request = match frame {
            Ok(request) => request,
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
            self.next_seq = Some(next_seq(seq));
            self.transfer = Transfer::Idle;
            return Envelope {
                seq,
                body: Response::Hello(self.info()),
            };
        }
        match self.next_seq {
            None => return refuse(seq, ProtocolError::NoSession),
            Some(expected) if expected != seq => {
                return refuse(seq, ProtocolError::Sequence { expected })
            }
            Some(_) => {}
        }
        let body = match self.handle(request.body) {
            Ok(body) => {
                self.next_seq = Some(next_seq(seq));
                body
            }
            Err(e) => Response::Error(e),
        };
        Envelope { seq, body }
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
        for c in self.build.chars() {
            if build.push(c).is_err() {
                break;
            }
        }
        DeviceInfo {
            version: PROTOCOL_VERSION,
            numeric,
            capacities: [N as u16; NODES],
            build,
        }
    }

    /// A fresh controller; on refusal the old one stays.
    fn rebuild(
        &mut self,
        params: Params,
        seed: u64,
        inputs: Inputs,
    ) -> Result<Response, ProtocolError> {
        self.robot
            .reset(params, seed, inputs)
            .map_err(ProtocolError::Engine)?;
        self.params = params;
        self.inputs = inputs;
        self.plan = Plan::FROZEN;
        self.transfer = Transfer::Idle;
        Ok(Response::Done)
    }

    fn handle(&mut self, request: Request) -> Result<Response, ProtocolError> {
        let engine = ProtocolError::Engine;
        Ok(match request {
            Request::Hello { .. } => unreachable_hello(),
            Request::Reset { seed } => self.rebuild(self.params, seed, self.inputs)?,
            Request::Configure {
                seed,
                params,
                inputs,
            } => self.rebuild(params, seed, inputs)?,
            Request::Reseed { seed } => {
                self.robot.reseed(seed);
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
                Response::Done
            }
            Request::EndEpisode => {
                self.robot.end_episode();
                Response::Done
            }
            Request::Stats => Response::Stats(self.robot.stats()),
            Request::SnapshotBegin { node } => self.snapshot_begin(node)?,
            Request::SnapshotChunk { index } => self.snapshot_chunk(index)?,
            Request::RestoreBegin { node, len, crc } => self.restore_begin(node, len, crc)?,
            Request::RestoreChunk { index, data } => self.restore_chunk(index, data)?,
            Request::RestoreCommit => self.restore_commit()?,
        })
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

    /// Chunk `index` of the download under way.
    fn snapshot_chunk(&self, index: u16) -> Result<Response, ProtocolError> {
        let Transfer::Download { len } = self.transfer else {
            return Err(ProtocolError::Transfer);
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

/// `Hello` is answered before dispatch.
fn unreachable_hello() -> Response {
    Response::Error(ProtocolError::NoSession)
}

fn node_of(index: u8) -> Result<Node, ProtocolError> {
    Node::ALL
        .get(index as usize)
        .copied()
        .ok_or(ProtocolError::Node)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Direction, Percept};
    use crate::I16F16;
    use serde::Serialize;

    type Small = Device<I16F16, 8>;

    /// The device's one reply to a frame holding `body` (a [`Request`], or
    /// any bytes that postcard writes as they are).
    fn ask(device: &mut Small, seq: u16, body: impl Serialize) -> Envelope<Response> {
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
        for index in [0, 1, u16::MAX] {
            let refused = Response::Error(ProtocolError::EmptyChunk);
            assert_eq!(ask(&mut d, 2, empty(index)).body, refused);
        }
        let chunk = Request::RestoreChunk {
            index: 0,
            data: heapless::Vec::from_slice(&[1, 2]).unwrap(),
        };
        assert_eq!(ask(&mut d, 2, chunk).body, Response::Done);
        // Past the announced length.
        let long = Request::RestoreChunk {
            index: 1,
            data: heapless::Vec::from_slice(&[3, 4, 5]).unwrap(),
        };
        let refused = Response::Error(ProtocolError::Transfer);
        assert_eq!(ask(&mut d, 3, long).body, refused);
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
}
