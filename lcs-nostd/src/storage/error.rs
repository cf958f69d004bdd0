//! What the rule store can refuse.

/// Why a rule store could not save or load a copy.
///
/// Compiled without the `storage` feature too, because a device that has no
/// store answers a save with [`StoreError::NoStorage`] over the link
/// ([`ProtocolError::Storage`](crate::protocol::ProtocolError::Storage)).
/// Variants keep their position, so an error sent over the link decodes the
/// same on both sides; new ones may come with a new protocol version.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum StoreError {
    /// The device keeps no rules across power loss.
    NoStorage,
    /// The flash driver failed a read, write or erase (a power cut, in
    /// [`RamFlash`]).
    ///
    #[cfg_attr(feature = "storage", doc = "[`RamFlash`]: super::RamFlash")]
    #[cfg_attr(not(feature = "storage"), doc = "[`RamFlash`]: super")]
    Flash,
    /// `sequential-storage` found the region corrupted beyond its repair.
    Corrupted,
    /// The region has no room for another copy.
    Full,
    /// The flash range is not on page boundaries, lies beyond the flash,
    /// has fewer than four pages, or its pages are smaller than an item.
    Region,
    /// A node's rule base is larger than the buffer lent for it (on save:
    /// it does not encode into it, or needs more parts than a node has; on
    /// load: the stored copy says it is longer).
    TooLarge,
    /// The newest intact copy was written in another record layout.
    Format {
        /// Its layout version.
        found: u16,
    },
    /// The newest intact copy holds rule bases of another encoding
    /// ([`RULES_ENCODING`]).
    ///
    #[cfg_attr(feature = "storage", doc = "[`RULES_ENCODING`]: super::RULES_ENCODING")]
    #[cfg_attr(not(feature = "storage"), doc = "[`RULES_ENCODING`]: super")]
    Version {
        /// Its encoding's version.
        found: u16,
    },
    /// The newest intact copy holds another numeric type's strengths.
    Numeric,
    /// The newest intact copy holds rule bases of other capacities.
    Capacity,
    /// The newest intact copy passed its checksums but a node does not
    /// decode into the rule base asked for, or it does not validate.
    Decode,
    /// `sequential-storage` refused the store's own use of it (a bug here).
    Internal,
}

impl core::fmt::Display for StoreError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoStorage => f.write_str("the device keeps no rules across power loss"),
            Self::Flash => f.write_str("the flash failed a read, write or erase"),
            Self::Corrupted => f.write_str("the storage region is corrupted beyond repair"),
            Self::Full => f.write_str("the storage region has no room for another copy"),
            Self::Region => f.write_str("the storage region is not whole pages of the flash"),
            Self::TooLarge => f.write_str("a node's rules do not fit the buffer"),
            Self::Format { found } => write!(f, "the saved copy has record layout {found}"),
            Self::Version { found } => {
                write!(
                    f,
                    "the saved copy's rules are of another encoding ({found})"
                )
            }
            Self::Numeric => f.write_str("the saved copy holds another numeric type"),
            Self::Capacity => f.write_str("the saved copy holds rule bases of other capacities"),
            Self::Decode => f.write_str("the saved copy does not decode into valid rules"),
            Self::Internal => f.write_str("the storage crate refused the store's request"),
        }
    }
}
