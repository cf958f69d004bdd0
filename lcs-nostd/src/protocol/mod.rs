//! The serial link between a host and the controller on a target.
//!
//! Frames are postcard messages with a CRC-32, COBS-encoded and ended by
//! `0x00` ([`frame`]); requests and responses are typed ([`message`]) and
//! numbered ([`seq`]); the device side owns the controller and answers every
//! frame ([`device`]). All of
//! it is `no_std` and allocation-free, so the same dispatcher runs in-process on
//! the host and on the firmware.

pub mod device;
pub mod frame;
pub mod message;
pub mod seq;
mod stored;

pub use crate::checksum::{crc32, Crc32};
pub use crate::robot::SNAPSHOT_BYTES;
pub use device::{Device, DeviceSlot};
pub use frame::{encode, Decoder, Envelope, FrameError, MAX_FRAME};
pub use message::{DeviceInfo, ProtocolError, Request, Response, CHUNK, PROTOCOL_VERSION};
pub use seq::{next_seq, UNKNOWN_SEQ};
