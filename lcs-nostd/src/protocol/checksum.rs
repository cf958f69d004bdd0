//! The project's one CRC-32: ISO-HDLC, as zlib and PNG compute it. Frames,
//! snapshots, rules files and trajectory hashes all use it.
//!
//! ```
//! use lcs_nostd::protocol::{crc32, Crc32};
//!
//! assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
//! let mut digest = Crc32::new();
//! digest.update(b"12345");
//! digest.update(b"6789");
//! assert_eq!(digest.finish(), 0xCBF4_3926);
//! ```

use crc::{Crc, Digest, CRC_32_ISO_HDLC};

static CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// The CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    CRC32.checksum(bytes)
}

/// A CRC-32 computed piece by piece.
#[derive(Clone)]
pub struct Crc32(Digest<'static, u32>);

impl Crc32 {
    /// Nothing hashed yet.
    pub fn new() -> Self {
        Self(CRC32.digest())
    }

    /// Hashes `bytes` after what came before.
    pub fn update(&mut self, bytes: &[u8]) {
        self.0.update(bytes);
    }

    /// The CRC-32 of everything hashed.
    pub fn finish(self) -> u32 {
        self.0.finalize()
    }
}

impl Default for Crc32 {
    fn default() -> Self {
        Self::new()
    }
}

impl core::fmt::Debug for Crc32 {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Crc32")
    }
}
