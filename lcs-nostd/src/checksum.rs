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

/// How the CRC is computed; every way gives the same value. On a
/// microcontroller bit by bit, without the 1 KiB table: it hashes a frame or
/// a rule base at a time, where the UART or the flash takes far longer. On
/// a host with the table, for the trajectory hashes of long runs.
#[cfg(target_os = "none")]
type Lookup = crc::NoTable;
#[cfg(not(target_os = "none"))]
type Lookup = crc::Table<1>;

static CRC32: Crc<u32, Lookup> = Crc::<u32, Lookup>::new(&CRC_32_ISO_HDLC);

/// The CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    CRC32.checksum(bytes)
}

/// A CRC-32 computed piece by piece.
#[derive(Clone)]
pub struct Crc32(Digest<'static, u32, Lookup>);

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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The firmware's table-less CRC is the host's.
        #[test]
        fn with_or_without_the_table_the_crc_is_the_same(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            let bitwise = Crc::<u32, crc::NoTable>::new(&CRC_32_ISO_HDLC);
            prop_assert_eq!(bitwise.checksum(&bytes), crc32(&bytes));
        }
    }
}
