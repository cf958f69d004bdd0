//! The serial link between a host and the controller on a target.
//!
//! Frames are postcard messages with a CRC-32, COBS-encoded and ended by
//! `0x00` ([`frame`]); requests and responses are typed ([`message`]) and
//! numbered ([`seq`]); the device side owns the controller and answers every
//! frame ([`device`]). All of
//! it is `no_std` and allocation-free, so the same dispatcher runs in-process on
//! the host and on the firmware.

pub mod checksum;
pub mod device;
pub mod frame;
pub mod message;
pub mod seq;
mod stored;

pub use checksum::{crc32, Crc32};
pub use device::{Device, DeviceSlot, SNAPSHOT_BYTES};
pub use frame::{encode, Decoder, Envelope, FrameError, MAX_FRAME};
pub use message::{DeviceInfo, ProtocolError, Request, Response, CHUNK, PROTOCOL_VERSION};
pub use seq::{next_seq, UNKNOWN_SEQ};
