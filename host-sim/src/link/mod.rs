//! The host side of the link: transports behind one trait, and a client that
//! numbers requests, times them out and retries them.
//!
//! A retry is safe: the device answers the request it ran last, sent again
//! under the same number, with the same reply and without running it again
//! (`lcs_nostd::protocol::device`), so a lost or damaged frame in either
//! direction costs a resend, not the session. The client resends after a
//! timeout estimated from the measured round trips (`retransmit.rs`), and at
//! once when a damaged frame comes back; [`fault::FaultInjector`] tests it.
//!
//! ```
//! use host_sim::link::{InProcess, Link};
//! use lcs_nostd::protocol::{Device, Request, Response};
//! use lcs_nostd::{Params, I16F16};
//!
//! let device: Device<I16F16, 16> = Device::new(Params::default(), 1, "doc").unwrap();
//! let mut link = Link::new(InProcess::new(device));
//! let info = link.hello().unwrap();
//! assert_eq!(info.numeric.as_str(), "i16f16");
//! assert_eq!(link.request(Request::EndEpisode).unwrap(), Response::Done);
//! ```

pub mod fault;
pub mod qemu;
pub mod remote;
mod retransmit;
/// The link firmware's defmt log (`target_link::log`).
pub use target_link::log as target_log;

use lcs_nostd::protocol::{
    encode, next_seq, Decoder, Device, DeviceInfo, Envelope, FrameError, ProtocolError, Request,
    Response, CHUNK, MAX_FRAME, PROTOCOL_VERSION, UNKNOWN_SEQ,
};
use lcs_nostd::robot::{Node, RULES_PER_SYSTEM, XCS_NODES, XCS_SLOTS};
use lcs_nostd::storage::{NoStorage, Persist};
use lcs_nostd::Strength;
use retransmit::RetransmitTimer;
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// Moves bytes to and from a device.
pub trait Transport {
    /// Sends all of `bytes`.
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()>;
    /// Receives some bytes into `buf`, waiting at most `timeout`; `Ok(0)`
    /// means nothing arrived in time.
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize>;
}

/// The device in this process, reached through its byte interface, so the
/// serial path is exercised even without a target; of the robot's
/// capacities by default, as [`Device`], and keeping its rules in `P`
/// (none by default), with `K` nodes of `X` slots for XCS (none by default;
/// [`InProcess::with_xcs`] makes the device with the hierarchy's).
pub struct InProcess<
    S: Strength,
    const N: usize = RULES_PER_SYSTEM,
    P = NoStorage,
    const X: usize = 0,
    const K: usize = 0,
> {
    /// On the heap: a device with XCS slots takes half a megabyte.
    device: Box<Device<S, N, X, K>>,
    store: P,
    autosave: u32,
    pending: VecDeque<u8>,
}

impl<S: Strength, const N: usize> InProcess<S, N> {
    /// Wraps `device`, which has no storage.
    pub fn new(device: Device<S, N>) -> Self {
        Self::with_store(device, NoStorage, 0)
    }
}

impl<S: Strength> InProcess<S, RULES_PER_SYSTEM, NoStorage, XCS_SLOTS, XCS_NODES> {
    /// A device without storage whose hierarchy may run XCS nodes as the
    /// host's [`XcsHierarchy`](lcs_nostd::robot::XcsHierarchy) does, as the
    /// link firmware built with the feature `xcs` does; it starts with
    /// `params`, seeded `seed`.
    ///
    /// # Errors
    ///
    /// What [`Device::new`] refuses.
    pub fn with_xcs(params: lcs_nostd::Params, seed: u64) -> Result<Self, lcs_nostd::Error> {
        // Boxed at once: each copy of the device on the stack is half a
        // megabyte.
        let device = Box::new(Device::new(params, seed, "host-sim inproc")?);
        Ok(Self::boxed(device, NoStorage, 0))
    }
}

impl<S: Strength, const N: usize, P: Persist, const X: usize, const K: usize>
    InProcess<S, N, P, X, K>
{
    /// Wraps `device` keeping its rules in `store` and, as the link
    /// firmware does, saving after the bytes that bring its learning
    /// settles since the last save to `autosave` ([`Device::autosave`]; 0:
    /// never; a failed save is tried again soon and counted in `Stats`).
    pub fn with_store(device: Device<S, N, X, K>, store: P, autosave: u32) -> Self {
        Self::boxed(Box::new(device), store, autosave)
    }

    /// [`InProcess::with_store`] of a device already on the heap.
    fn boxed(device: Box<Device<S, N, X, K>>, store: P, autosave: u32) -> Self {
        Self {
            device,
            store,
            autosave,
            pending: VecDeque::new(),
        }
    }

    /// The device, for inspection.
    pub fn device(&self) -> &Device<S, N, X, K> {
        &self.device
    }

    /// The device and its store, taken back (a test's power-off).
    pub fn into_parts(self) -> (Device<S, N, X, K>, P) {
        (*self.device, self.store)
    }
}

impl<S: Strength, const N: usize, P: Persist, const X: usize, const K: usize> Transport
    for InProcess<S, N, P, X, K>
{
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        let pending = &mut self.pending;
        self.device.receive_observed(
            bytes,
            &mut self.store,
            |reply| pending.extend(reply),
            |_| {},
        );
        let _ = self.device.autosave(self.autosave, &mut self.store);
        Ok(())
    }

    fn receive(&mut self, buf: &mut [u8], _timeout: Duration) -> std::io::Result<usize> {
        let n = buf.len().min(self.pending.len());
        for (slot, byte) in buf.iter_mut().zip(self.pending.drain(..n)) {
            *slot = byte;
        }
        Ok(n)
    }
}

/// A device behind a TCP socket, such as QEMU's UART chardev.
pub struct Tcp {
    stream: TcpStream,
}

impl Tcp {
    /// Connects to `address` (`host:port`), waiting at most `timeout`.
    pub fn connect(address: &str, timeout: Duration) -> std::io::Result<Self> {
        let stream = target_link::qemu::connect(address, timeout)?;
        Ok(Self { stream })
    }
}

impl Transport for Tcp {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.stream.send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.stream.receive(buf, timeout)
    }
}

/// A connected socket, as [`Tcp`] holds and QEMU's UART is
/// ([`qemu::Qemu::uart`]).
impl Transport for TcpStream {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.write_all(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.set_read_timeout(Some(timeout.max(Duration::from_millis(1))))?;
        match self.read(buf) {
            Ok(0) => Err(std::io::Error::new(
                std::io::ErrorKind::ConnectionAborted,
                "the device closed the link",
            )),
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }
}

/// A device on a serial port, such as a board's USB UART.
pub struct Serial {
    port: Box<dyn serialport::SerialPort>,
}

impl Serial {
    /// Opens `path` at `baud` bits per second, 8N1, no flow control.
    pub fn open(path: &str, baud: u32) -> std::io::Result<Self> {
        let port = serialport::new(path, baud)
            .timeout(Duration::from_millis(10))
            .open()
            .map_err(std::io::Error::from)?;
        Ok(Self { port })
    }
}

impl Transport for Serial {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.port.write_all(bytes)?;
        self.port.flush()
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.port
            .set_timeout(timeout.max(Duration::from_millis(1)))
            .map_err(std::io::Error::from)?;
        match self.port.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => Ok(0),
            Err(e) => Err(e),
        }
    }
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        (**self).send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        (**self).receive(buf, timeout)
    }
}

/// A transport lent, so that its owner can inspect it after a link is done.
impl<T: Transport + ?Sized> Transport for &mut T {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        (**self).send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        (**self).receive(buf, timeout)
    }
}

/// Why a request failed.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The transport failed: the device is gone.
    #[error("link: {0}")]
    Io(#[from] std::io::Error),
    /// No answer within the timeout, after every retry.
    #[error("no answer from the device within {timeout:?} ({attempts} attempts)")]
    Timeout {
        /// The longest a request may wait ([`Link::timeout`]).
        timeout: Duration,
        /// Times the request was sent.
        attempts: u32,
    },
    /// The device speaks another protocol version.
    #[error("the device speaks protocol version {device}, this host {PROTOCOL_VERSION}")]
    Version {
        /// The device's version.
        device: u16,
    },
    /// The device refused the request.
    #[error("the device refused the request: {0:?}")]
    Refused(ProtocolError),
    /// A request that cannot be framed (an encoding error on this side).
    #[error("the request does not make a frame: {0:?}")]
    Frame(FrameError),
    /// No answer, but bytes that made no frame arrived: what came back, so
    /// a wrong baud rate, a wrong port or a firmware printing text shows.
    #[error("no valid answer from the device: {frames} bad frame(s) ({error:?}) arrived instead; the first bytes were {excerpt}")]
    Garbage {
        /// The last decoding error.
        error: FrameError,
        /// Bad frames received.
        frames: u32,
        /// The first bytes received, in hex (at most 16).
        excerpt: String,
    },
    /// An earlier request went unanswered, so whether the device ran it,
    /// and so which number it expects, is unknown: only a `Hello` goes out
    /// until one opens the session again ([`Link::hello`]).
    #[error("an earlier request went unanswered: open the session again (hello) before the next")]
    Unsynced,
    /// The device answered with a response of another kind.
    #[error("unexpected answer from the device: {0:?}")]
    Unexpected(Box<Response>),
    /// A downloaded rule base does not match the length or CRC-32 the device announced.
    #[error("the snapshot of {node} arrived corrupt (length or CRC-32 mismatch)")]
    Corrupt {
        /// The node's name.
        node: &'static str,
    },
}

/// Bytes that arrived during one request and made no frame.
#[derive(Default)]
struct Noise {
    error: Option<FrameError>,
    frames: u32,
    head: heapless::Vec<u8, 16>,
}

impl Noise {
    /// Keeps the first bytes received, for the report.
    fn first_bytes(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            if self.head.push(byte).is_err() {
                break;
            }
        }
    }

    fn excerpt(&self) -> String {
        let hex: Vec<String> = self.head.iter().map(|b| format!("{b:02x}")).collect();
        let text: String = self
            .head
            .iter()
            .map(|&b| {
                if b.is_ascii_graphic() || b == b' ' {
                    b as char
                } else {
                    '.'
                }
            })
            .collect();
        format!("{} ({text:?})", hex.join(" "))
    }
}

/// A client: one request, one response, in order.
pub struct Link<T: Transport> {
    transport: T,
    decoder: Decoder,
    inbox: VecDeque<Result<Envelope<Response>, FrameError>>,
    /// What arrived during the current request that made no frame.
    noise: Noise,
    /// The next request's number, counted with [`next_seq`] as the device counts.
    seq: u16,
    /// The longest one request may go unanswered, all its sends together.
    pub timeout: Duration,
    /// When to send again.
    timer: RetransmitTimer,
    /// A request went unanswered: the next number is not known to be the
    /// device's ([`LinkError::Unsynced`]).
    unsynced: bool,
}

/// Resends at once, per request, on a damaged frame: a few, so that a
/// device or a line that sends nothing but garbage is resent to at the
/// timer's pace, not in a busy loop.
const PROMPT_RESENDS: u32 = 2;

/// What came back for one send of a request.
enum Reply {
    /// Its answer.
    Answer(Response),
    /// A damaged frame: the request's or the answer's, most likely.
    Damaged,
    /// Nothing in time.
    Silence,
}

impl<T: Transport> Link<T> {
    /// A client over `transport` with a 5 s timeout.
    pub fn new(transport: T) -> Self {
        Self {
            transport,
            decoder: Decoder::new(),
            inbox: VecDeque::new(),
            noise: Noise::default(),
            seq: 0,
            timeout: Duration::from_secs(5),
            timer: RetransmitTimer::new(),
            unsynced: false,
        }
    }

    /// The transport, for inspection.
    pub fn transport(&mut self) -> &mut T {
        &mut self.transport
    }

    /// The transport, taken back.
    pub fn into_transport(self) -> T {
        self.transport
    }

    /// Has the device write its rules to its flash as the newest copy.
    pub fn save_rules(&mut self) -> Result<(), LinkError> {
        match self.request(Request::SaveRules)? {
            Response::Saved => Ok(()),
            other => Err(LinkError::Unexpected(Box::new(other))),
        }
    }

    /// Has the device restore the newest copy in its flash; `false` when it
    /// holds none (the rules are then unchanged).
    pub fn load_rules(&mut self) -> Result<bool, LinkError> {
        match self.request(Request::LoadRules)? {
            Response::Loaded { found } => Ok(found),
            other => Err(LinkError::Unexpected(Box::new(other))),
        }
    }

    /// Opens the session and returns what the device reports.
    pub fn hello(&mut self) -> Result<DeviceInfo, LinkError> {
        match self.request(Request::Hello {
            version: PROTOCOL_VERSION,
        }) {
            Ok(Response::Hello(info)) if info.version == PROTOCOL_VERSION => Ok(info),
            Ok(Response::Hello(info)) => Err(LinkError::Version {
                device: info.version,
            }),
            Ok(other) => Err(LinkError::Unexpected(Box::new(other))),
            Err(LinkError::Refused(ProtocolError::Version { device })) => {
                Err(LinkError::Version { device })
            }
            Err(e) => Err(e),
        }
    }

    /// Sends `request` and waits for its response; a refusal is an error.
    /// An unanswered request is sent again with the same sequence number,
    /// after the retransmission timeout (estimated from the round trips,
    /// doubled on each loss) or at once when a damaged frame arrives (at
    /// most twice): if the first copy was lost the device
    /// runs the second; if only the answer was lost the device sends that
    /// answer again without running the request twice. A refusal takes the
    /// request's number as an answer does when the session took the request
    /// ([`ProtocolError::took_number`]), so a late copy of it cannot pass
    /// for the next request's answer. It gives up, with
    /// [`LinkError::Timeout`] (or [`LinkError::Garbage`] if bad frames
    /// came), once [`Link::timeout`] has passed since the first send.
    pub fn request(&mut self, request: Request) -> Result<Response, LinkError> {
        // Another request under a number the device may have taken could
        // be refused, or answered by the late reply to the lost one.
        if self.unsynced && !matches!(request, Request::Hello { .. }) {
            return Err(LinkError::Unsynced);
        }
        let seq = self.seq;
        let mut buf = [0u8; MAX_FRAME];
        let frame = encode(
            &Envelope {
                seq,
                body: request.clone(),
            },
            &mut buf,
        )
        .map_err(LinkError::Frame)?
        .to_vec();
        self.noise = Noise::default();
        // A timeout too long to add is none.
        let deadline = Instant::now().checked_add(self.timeout);
        let mut sends = 0u32;
        while sends == 0 || deadline.is_none_or(|d| Instant::now() < d) {
            let sent = Instant::now();
            self.transport.send(&frame)?;
            sends += 1;
            let prompt = sends <= PROMPT_RESENDS;
            let resend = sent + self.timer.timeout();
            let until = deadline.map_or(resend, |d| resend.min(d));
            match self.await_reply(seq, until, prompt)? {
                Reply::Answer(response) => {
                    if sends == 1 {
                        self.timer.measured(sent.elapsed());
                    }
                    self.timer.answered();
                    self.unsynced = false;
                    if !matches!(&response, Response::Error(e) if !e.took_number()) {
                        self.seq = next_seq(seq);
                    }
                    return match response {
                        Response::Error(e) => Err(LinkError::Refused(e)),
                        response => Ok(response),
                    };
                }
                Reply::Damaged => {}
                Reply::Silence => self.timer.lost(),
            }
        }
        self.unsynced = true;
        Err(match self.noise.error {
            Some(error) => LinkError::Garbage {
                error,
                frames: self.noise.frames,
                excerpt: self.noise.excerpt(),
            },
            None => LinkError::Timeout {
                timeout: self.timeout,
                attempts: sends,
            },
        })
    }

    /// Downloads `node`'s rule base (postcard bytes), checking the length and
    /// CRC-32 the device announced.
    pub fn download(&mut self, node: Node) -> Result<Vec<u8>, LinkError> {
        let (len, crc, chunks) = match self.request(Request::SnapshotBegin { node: node as u8 })? {
            Response::Snapshot { len, crc, chunks } => (len, crc, chunks),
            other => return Err(LinkError::Unexpected(Box::new(other))),
        };
        let mut bytes = Vec::with_capacity(len as usize);
        for index in 0..chunks {
            match self.request(Request::SnapshotChunk { index })? {
                Response::Chunk { index: i, data } if i == index => bytes.extend_from_slice(&data),
                other => return Err(LinkError::Unexpected(Box::new(other))),
            }
        }
        if bytes.len() != len as usize || lcs_nostd::protocol::crc32(&bytes) != crc {
            return Err(LinkError::Corrupt { node: node.name() });
        }
        Ok(bytes)
    }

    /// Downloads the population of `node`'s XCS learner, one
    /// macro-classifier a chunk, checked against the snapshot's CRC-32.
    pub fn download_xcs<S: Strength>(
        &mut self,
        node: Node,
    ) -> Result<Vec<lcs_nostd::xcs::XcsClassifier<S>>, LinkError> {
        let begin = Request::XcsSnapshotBegin { node: node as u8 };
        let (classifiers, crc) = match self.request(begin)? {
            Response::XcsSnapshot { classifiers, crc } => (classifiers, crc),
            other => return Err(LinkError::Unexpected(Box::new(other))),
        };
        let corrupt = || LinkError::Corrupt { node: node.name() };
        let mut hash = lcs_nostd::protocol::Crc32::new();
        let mut population = Vec::with_capacity(usize::from(classifiers));
        for index in 0..classifiers {
            match self.request(Request::SnapshotChunk { index })? {
                Response::Chunk { index: i, data } if i == index => {
                    hash.update(&data);
                    population.push(postcard::from_bytes(&data).map_err(|_| corrupt())?);
                }
                other => return Err(LinkError::Unexpected(Box::new(other))),
            }
        }
        if hash.finish() != crc {
            return Err(corrupt());
        }
        Ok(population)
    }

    /// Uploads `bytes` as `node`'s rule base; the device swaps it in only if
    /// it checks and decodes.
    pub fn upload(&mut self, node: Node, bytes: &[u8]) -> Result<(), LinkError> {
        self.upload_announcing(node, bytes, lcs_nostd::protocol::crc32(bytes))
    }

    /// [`Link::upload`] announcing CRC-32 `crc`, right or not (for fault tests).
    pub fn upload_announcing(
        &mut self,
        node: Node,
        bytes: &[u8],
        crc: u32,
    ) -> Result<(), LinkError> {
        let len =
            u16::try_from(bytes.len()).map_err(|_| LinkError::Refused(ProtocolError::TooLarge))?;
        self.request(Request::RestoreBegin {
            node: node as u8,
            len,
            crc,
        })?;
        for (index, chunk) in bytes.chunks(CHUNK).enumerate() {
            let data = heapless::Vec::from_slice(chunk)
                .map_err(|_| LinkError::Refused(ProtocolError::TooLarge))?;
            self.request(Request::RestoreChunk {
                index: index as u16,
                data,
            })?;
        }
        self.request(Request::RestoreCommit)?;
        Ok(())
    }

    /// The response numbered `seq` if it comes by `deadline`; with
    /// `prompt`, a damaged frame (one that arrived here, or the device's
    /// reply to one) ends the wait at once.
    fn await_reply(
        &mut self,
        seq: u16,
        deadline: Instant,
        prompt: bool,
    ) -> Result<Reply, LinkError> {
        let mut looked = false;
        loop {
            while let Some(reply) = self.inbox.pop_front() {
                match reply {
                    // `seq` is never UNKNOWN_SEQ, so this is the answer.
                    Ok(envelope) if envelope.seq == seq => return Ok(Reply::Answer(envelope.body)),
                    Ok(envelope) if envelope.seq == UNKNOWN_SEQ && prompt => {
                        return Ok(Reply::Damaged)
                    }
                    Err(_) if prompt => return Ok(Reply::Damaged),
                    // A late answer to an earlier send, or noise: skip it.
                    _ => continue,
                }
            }
            // At least one look, even past the deadline: a device in this
            // process answers during the send, which may itself take that long.
            let remaining = deadline.saturating_duration_since(Instant::now());
            if remaining.is_zero() && looked {
                return Ok(Reply::Silence);
            }
            looked = true;
            let mut buf = [0u8; 512];
            let n = self.transport.receive(&mut buf, remaining)?;
            self.noise.first_bytes(&buf[..n]);
            let (inbox, noise) = (&mut self.inbox, &mut self.noise);
            self.decoder.feed::<Response>(&buf[..n], |reply| {
                if let Err(error) = reply {
                    noise.error = Some(error);
                    noise.frames = noise.frames.saturating_add(1);
                }
                inbox.push_back(reply)
            });
        }
    }
}

/// Where the device is, as given on the command line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinkSpec {
    /// A device in this process, through its byte interface (`inproc`).
    InProcess,
    /// The firmware booted here under QEMU (`qemu`).
    Qemu,
    /// A device behind a TCP socket (`tcp:HOST:PORT`), such as QEMU's UART.
    Tcp(String),
    /// A device on a serial port (`serial:PATH@BAUD`).
    Serial {
        /// The port, such as `/dev/ttyACM0`.
        path: String,
        /// Bits per second.
        baud: u32,
    },
}

/// A `--link` value that names no link.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("unknown link {0:?}: use inproc, qemu, tcp:HOST:PORT or serial:PATH@BAUD")]
pub struct LinkSpecError(pub String);

impl std::str::FromStr for LinkSpec {
    type Err = LinkSpecError;

    fn from_str(text: &str) -> Result<Self, LinkSpecError> {
        let bad = || LinkSpecError(text.to_string());
        match text.split_once(':') {
            None if text == "inproc" => Ok(LinkSpec::InProcess),
            None if text == "qemu" => Ok(LinkSpec::Qemu),
            Some(("tcp", address))
                if address
                    .rsplit_once(':')
                    .is_some_and(|(h, p)| !h.is_empty() && p.parse::<u16>().is_ok()) =>
            {
                Ok(LinkSpec::Tcp(address.to_string()))
            }
            Some(("serial", port)) => {
                let (path, baud) = port.rsplit_once('@').ok_or_else(bad)?;
                match baud.parse::<u32>() {
                    Ok(baud) if !path.is_empty() && baud > 0 => Ok(LinkSpec::Serial {
                        path: path.to_string(),
                        baud,
                    }),
                    _ => Err(bad()),
                }
            }
            _ => Err(bad()),
        }
    }
}

impl std::fmt::Display for LinkSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkSpec::InProcess => write!(f, "inproc"),
            LinkSpec::Qemu => write!(f, "qemu"),
            LinkSpec::Tcp(address) => write!(f, "tcp:{address}"),
            LinkSpec::Serial { path, baud } => write!(f, "serial:{path}@{baud}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_specs_parse() {
        assert_eq!("inproc".parse(), Ok(LinkSpec::InProcess));
        assert_eq!("qemu".parse(), Ok(LinkSpec::Qemu));
        assert_eq!(
            "tcp:127.0.0.1:4444".parse(),
            Ok(LinkSpec::Tcp("127.0.0.1:4444".into()))
        );
        let serial = LinkSpec::Serial {
            path: "/dev/ttyACM0".into(),
            baud: 115_200,
        };
        assert_eq!("serial:/dev/ttyACM0@115200".parse(), Ok(serial.clone()));
        for spec in [LinkSpec::InProcess, LinkSpec::Qemu, serial] {
            assert_eq!(spec.to_string().parse(), Ok(spec));
        }
        for bad in [
            "",
            "tcp:",
            "tcp:host",
            "tcp::1",
            "tcp:host:99999",
            "udp:h:1",
            "serial:/dev/ttyACM0",
            "serial:@9600",
            "serial:/dev/ttyS0@0",
            "serial:/dev/ttyS0@fast",
        ] {
            assert!(bad.parse::<LinkSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_missing_serial_port_is_a_clear_error() {
        let error = Serial::open("/dev/nonexistent-lcs-port", 115_200)
            .err()
            .unwrap();
        assert!(
            error.to_string().contains("nonexistent")
                || error.kind() == std::io::ErrorKind::NotFound,
            "{error}"
        );
    }

    #[test]
    fn a_closed_port_is_a_clear_error() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let address = listener.local_addr().unwrap().to_string();
        drop(listener);
        let error = Tcp::connect(&address, Duration::from_millis(200))
            .err()
            .unwrap();
        assert_eq!(error.kind(), std::io::ErrorKind::ConnectionRefused);
    }

    /// A transport whose replies are lost while `mute`.
    struct Mute<T> {
        inner: T,
        mute: bool,
    }

    impl<T: Transport> Transport for Mute<T> {
        fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
            self.inner.send(bytes)
        }

        fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
            let n = self.inner.receive(buf, timeout)?;
            Ok(if self.mute { 0 } else { n })
        }
    }

    #[test]
    fn after_a_request_goes_unanswered_only_a_hello_goes_out() {
        let device: Device<lcs_nostd::I16F16, 8> =
            Device::new(lcs_nostd::Params::default(), 1, "test").unwrap();
        let mut link = Link::new(Mute {
            inner: InProcess::new(device),
            mute: false,
        });
        link.hello().unwrap();
        link.timeout = Duration::from_millis(30);
        link.transport().mute = true;
        // The device ran it; only its answers were lost.
        assert!(matches!(
            link.request(Request::Stats),
            Err(LinkError::Timeout { .. })
        ));
        link.transport().mute = false;
        // Under the same number another request would be refused as a
        // replay, or take a late answer for its own.
        assert!(matches!(
            link.request(Request::EndEpisode),
            Err(LinkError::Unsynced)
        ));
        link.hello().unwrap();
        assert_eq!(link.request(Request::EndEpisode).unwrap(), Response::Done);
    }

    #[test]
    fn a_device_that_goes_away_is_reported_within_the_timeout() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let address = listener.local_addr().unwrap().to_string();
        let server = std::thread::spawn(move || {
            let (stream, _) = listener.accept().unwrap();
            drop(stream);
        });
        let mut link = Link::new(Tcp::connect(&address, Duration::from_secs(1)).unwrap());
        link.timeout = Duration::from_millis(300);
        server.join().unwrap();
        let started = Instant::now();
        let error = link.hello().unwrap_err();
        assert!(matches!(error, LinkError::Io(_)), "{error}");
        assert!(started.elapsed() < Duration::from_secs(2));
    }
}
