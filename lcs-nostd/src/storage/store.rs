//! The rule store: copies of the hierarchy's rules in a flash region.

use super::format::{
    commit_key, parse_part, part_key, Commit, Found, NodeRecord, COMMIT_BYTES, MAX_PARTS,
    PART_BYTES, PART_HEADER, RULES_ENCODING, SLOTS,
};
use super::{NodeRules, Persist, StoreError};
use crate::checksum::{crc32, Crc32};
use crate::robot::{Node, NodeMap};
use core::ops::Range;
use embassy_futures::block_on;
use embedded_storage_async::nor_flash::NorFlash;
use sequential_storage::cache::{Cache, Uncached};
use sequential_storage::map::{MapConfig, MapStorage, SerializationError, Value};

/// Bytes of the buffer every map item is read and written through: a key,
/// a part's header and its bytes. It lives on the stack of a save or load
/// only, which is shallower than a learning cycle's.
pub const ITEM_BYTES: usize = 1 + PART_HEADER + PART_BYTES;

/// The map's cache: none, so nothing in RAM can disagree with the flash
/// after a power cut, and the store costs almost no RAM.
type NoCache = Cache<Uncached, Uncached, Uncached, u8>;

/// A buffer on a word boundary: some flash drivers write from RAM by words.
#[repr(C, align(4))]
struct Aligned<const N: usize>([u8; N]);

/// A fresh item buffer.
fn item() -> Aligned<ITEM_BYTES> {
    Aligned([0; ITEM_BYTES])
}

/// What the flash holds, once read: the newest intact copy and the highest
/// generation any commit announces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Known {
    /// Slot of the newest intact copy.
    newest: Option<u8>,
    /// The newest generation seen (in [`newer`]'s order), intact or not.
    highest: u32,
}

/// Whether generation `a` is newer than `b` in serial-number arithmetic
/// (RFC 1982): a save's generation is one above the newest, wrapping from
/// `u32::MAX` to 0, and the two slots' generations are never 2^31 apart,
/// so the newer copy stays newer across the wrap.
fn newer(a: u32, b: u32) -> bool {
    let ahead = a.wrapping_sub(b);
    ahead != 0 && ahead < 1 << 31
}

/// One part as it is written: the copy's generation, then its bytes.
struct Part<'a> {
    generation: u32,
    bytes: &'a [u8],
}

impl<'a> Value<'a> for Part<'a> {
    fn serialize_into(&self, buffer: &mut [u8]) -> Result<usize, SerializationError> {
        let len = PART_HEADER + self.bytes.len();
        let slot = buffer
            .get_mut(..len)
            .ok_or(SerializationError::BufferTooSmall)?;
        let (head, tail) = slot.split_at_mut(PART_HEADER);
        head.copy_from_slice(&self.generation.to_le_bytes());
        tail.copy_from_slice(self.bytes);
        Ok(len)
    }

    fn deserialize_from(buffer: &'a [u8]) -> Result<(Self, usize), SerializationError> {
        let (generation, bytes) = parse_part(buffer).ok_or(SerializationError::InvalidFormat)?;
        Ok((Self { generation, bytes }, buffer.len()))
    }
}

impl<'a> Value<'a> for Commit {
    fn serialize_into(&self, buffer: &mut [u8]) -> Result<usize, SerializationError> {
        buffer
            .get_mut(..COMMIT_BYTES)
            .ok_or(SerializationError::BufferTooSmall)?
            .copy_from_slice(&self.encode());
        Ok(COMMIT_BYTES)
    }

    fn deserialize_from(buffer: &'a [u8]) -> Result<(Self, usize), SerializationError> {
        match Self::parse(buffer) {
            Some(Found::Commit(commit)) => Ok((commit, COMMIT_BYTES)),
            _ => Err(SerializationError::InvalidFormat),
        }
    }
}

/// Copies of the five rule bases of the robot's hierarchy in the region
/// `range` of the NOR flash `F`, saved and loaded one node at a time.
///
/// **Layout.** The region is a `sequential-storage` map (no cache). A copy
/// is each node's postcard bytes cut into parts of at most
/// [`PART_BYTES`](super::PART_BYTES), each one map item tagged with the
/// copy's generation, and a commit that names the generation, the rules'
/// encoding, numeric type, capacities, and each node's length and CRC-32.
/// Parts and commit live in one of two slots (the keys are in `format.rs`).
///
/// **Save.** [`Persist::save`] writes the slot that does *not* hold the
/// newest intact copy: each node's parts in turn (serialised into the
/// lent buffer, its CRC taken there), then the commit, with a generation
/// one above the newest seen (wrapping from `u32::MAX` to 0: generations
/// compare as serial numbers, so saves go on past the wrap). Until the commit is written whole the
/// slot's commit names an older generation than its parts (or its parts
/// are missing), so it is not intact, and the other slot still is. The map
/// keeps every key's newest value across page erases (it copies live items
/// out of a page before erasing it), and its items carry CRCs of their own,
/// so a torn item reads as absent. A region too small for both slots'
/// records fails the save with [`StoreError::Full`], and the previous copy
/// stays: two copies and two spare pages are enough (a slot's part keys
/// stay live, so count its largest copy).
///
/// **Load.** [`Persist::load`] takes the slot with the higher generation,
/// checks that every part is there, of its generation, and that each
/// node's bytes have the commit's length and CRC, streaming them through
/// the item buffer (*intact*); if not, it takes the other slot. The newest
/// intact copy must then be of this rules encoding
/// ([`RULES_ENCODING`](super::RULES_ENCODING)) and
/// [`Layout`](super::Layout), else it is refused with a typed error rather
/// than decoded. Then each node is read into the lent buffer, its CRC
/// checked again, and [`NodeRules::check`]ed; only when all five pass is
/// each read once more and [`NodeRules::restore`]d.
///
/// The API is blocking: each call runs the map's futures with
/// `embassy_futures::block_on`, so `F`'s futures must complete without an
/// executor's wakeups (a polled driver, like the NVMC's or [`RamFlash`]'s).
///
/// [`RamFlash`]: super::RamFlash
pub struct RuleStore<F: NorFlash> {
    map: MapStorage<u8, F, NoCache>,
    /// What the flash holds, when known (after a load or a save).
    known: Option<Known>,
}

impl<F: NorFlash> core::fmt::Debug for RuleStore<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RuleStore")
            .field("range", &self.map.flash_range())
            .field("known", &self.known)
            .finish_non_exhaustive()
    }
}

/// The flash's word: the larger of its read and write sizes.
const fn word<F: NorFlash>() -> usize {
    if F::READ_SIZE > F::WRITE_SIZE {
        F::READ_SIZE
    } else {
        F::WRITE_SIZE
    }
}

/// Maps `sequential-storage`'s errors onto the store's.
fn map_error<E>(error: sequential_storage::Error<E>) -> StoreError {
    match error {
        sequential_storage::Error::Storage { .. } => StoreError::Flash,
        sequential_storage::Error::FullStorage => StoreError::Full,
        sequential_storage::Error::Corrupted { .. } => StoreError::Corrupted,
        _ => StoreError::Internal,
    }
}

impl<F: NorFlash> RuleStore<F> {
    /// A store in `range` of `flash` (whole pages). Nothing is read or
    /// written yet.
    ///
    /// # Errors
    ///
    /// [`StoreError::Region`] when `range` is not on page boundaries, lies
    /// beyond the flash, has fewer than four pages, or its pages are too
    /// small for an item of [`ITEM_BYTES`].
    pub fn new(flash: F, range: Range<u32>) -> Result<Self, StoreError> {
        if range.end as usize > flash.capacity() {
            return Err(StoreError::Region);
        }
        let pages = (range.end.saturating_sub(range.start) as usize) / F::ERASE_SIZE;
        let config = MapConfig::<F>::try_new(range).map_err(|_| StoreError::Region)?;
        let item = MapStorage::<u8, F, NoCache>::item_overhead_size() as usize
            + ITEM_BYTES.next_multiple_of(word::<F>());
        if pages < 4 || item > F::ERASE_SIZE - 2 * word::<F>() {
            return Err(StoreError::Region);
        }
        Ok(Self {
            map: MapStorage::new(flash, config, Cache::new_uncached()),
            known: None,
        })
    }

    /// Erases the whole region: no copy is left.
    ///
    /// # Errors
    ///
    /// [`StoreError::Flash`] when the flash fails to erase.
    pub fn erase(&mut self) -> Result<(), StoreError> {
        self.known = None;
        block_on(self.map.erase_all()).map_err(map_error)?;
        self.known = Some(Known {
            newest: None,
            highest: 0,
        });
        Ok(())
    }

    /// The flash, to cut its power in a test. Changing the region's bytes
    /// behind the store makes what it knows of them wrong until its next
    /// load.
    pub fn flash_mut(&mut self) -> &mut F {
        self.map.flash()
    }

    /// Forgets what it knows of the region, as a new store over the same
    /// flash would: the next save or load reads it anew (a reboot, without
    /// moving the store; it holds nothing else).
    pub fn forget(&mut self) {
        self.known = None;
    }

    /// Gives the flash back.
    pub fn into_flash(self) -> F {
        self.map.destroy().0
    }

    /// Stores `value` under `key` as it is: for tests that write records
    /// the store would not.
    #[cfg(test)]
    pub(super) fn put_raw(&mut self, key: u8, value: &[u8]) -> Result<(), StoreError> {
        self.known = None;
        block_on(self.map.store_item(&mut item().0, &key, &value)).map_err(map_error)
    }

    /// The commit of `slot`, if any.
    fn fetch_commit(&mut self, slot: u8) -> Result<Option<Found>, StoreError> {
        let mut item = item();
        let value = block_on(self.map.fetch_item::<&[u8]>(&mut item.0, &commit_key(slot)))
            .map_err(map_error)?;
        // A value too short to name its format cannot be a commit of any format.
        Ok(value.and_then(Commit::parse))
    }

    /// Reads `node`'s bytes of the copy `commit` announces in `slot`,
    /// part by part, into `into` when given; `false` unless every part is
    /// there, of its generation, making the node's length and CRC.
    fn read_node(
        &mut self,
        slot: u8,
        commit: &Commit,
        node: Node,
        mut into: Option<&mut [u8]>,
    ) -> Result<bool, StoreError> {
        let record = commit.nodes[node];
        if record.parts() > MAX_PARTS {
            return Ok(false);
        }
        let len = usize::from(record.len);
        let mut digest = Crc32::new();
        let mut at = 0usize;
        let mut item = item();
        for index in 0..record.parts() {
            let key = part_key(slot, node, index);
            let Some(value) =
                block_on(self.map.fetch_item::<&[u8]>(&mut item.0, &key)).map_err(map_error)?
            else {
                return Ok(false);
            };
            let Some((_, bytes)) = parse_part(value).filter(|(g, _)| *g == commit.generation)
            else {
                return Ok(false);
            };
            let Some(end) = at.checked_add(bytes.len()).filter(|&end| end <= len) else {
                return Ok(false);
            };
            if let Some(into) = into.as_deref_mut() {
                into.get_mut(at..end)
                    .ok_or(StoreError::TooLarge)?
                    .copy_from_slice(bytes);
            }
            digest.update(bytes);
            at = end;
        }
        Ok(at == len && digest.finish() == record.crc)
    }

    /// Whether `slot` holds every node of the copy `commit` announces.
    fn intact(&mut self, slot: u8, commit: &Commit) -> Result<bool, StoreError> {
        for node in Node::ALL {
            if !self.read_node(slot, commit, node, None)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Reads both commits and checks which slot holds the newest intact
    /// copy; also the commit of that copy, or of a newer one of another
    /// format.
    fn scan(&mut self) -> Result<(Known, Option<Found>), StoreError> {
        let mut found = [None, None];
        for (slot, commit) in SLOTS.into_iter().zip(&mut found) {
            *commit = self.fetch_commit(slot)?;
        }
        let generations = found.map(|commit| commit.map(|f| f.generation()));
        let second_newer = match generations {
            [Some(first), Some(second)] => newer(second, first),
            [first, second] => first.is_none() && second.is_some(),
        };
        let highest = generations[usize::from(second_newer)].unwrap_or(0);
        // Newest first.
        let mut order = [(SLOTS[0], found[0]), (SLOTS[1], found[1])];
        if second_newer {
            order.swap(0, 1);
        }
        for (slot, found) in order {
            match found {
                Some(foreign @ Found::Foreign { .. }) => {
                    let known = Known {
                        newest: None,
                        highest,
                    };
                    return Ok((known, Some(foreign)));
                }
                Some(Found::Commit(commit)) if self.intact(slot, &commit)? => {
                    let known = Known {
                        newest: Some(slot),
                        highest,
                    };
                    return Ok((known, Some(Found::Commit(commit))));
                }
                _ => {}
            }
        }
        let known = Known {
            newest: None,
            highest,
        };
        Ok((known, None))
    }

    /// What is known of the flash, read if need be.
    fn known(&mut self) -> Result<Known, StoreError> {
        match self.known {
            Some(known) => Ok(known),
            None => {
                let (known, _) = self.scan()?;
                self.known = Some(known);
                Ok(known)
            }
        }
    }

    /// Writes `bytes` as `node`'s parts in `slot`, of `generation`.
    fn write_node(
        &mut self,
        slot: u8,
        generation: u32,
        node: Node,
        bytes: &[u8],
    ) -> Result<(), StoreError> {
        let mut item = item();
        for (index, chunk) in bytes.chunks(PART_BYTES).enumerate() {
            let part = Part {
                generation,
                bytes: chunk,
            };
            let key = part_key(slot, node, index);
            block_on(self.map.store_item(&mut item.0, &key, &part)).map_err(map_error)?;
        }
        Ok(())
    }
}

impl<F: NorFlash> Persist for RuleStore<F> {
    /// # Errors
    ///
    /// [`StoreError::TooLarge`] when a node does not serialise into `buf`
    /// or needs more than [`MAX_PARTS`](super::MAX_PARTS) parts;
    /// [`StoreError::Flash`], [`StoreError::Full`] or
    /// [`StoreError::Corrupted`] when the flash or the map fail.
    fn save(&mut self, rules: &dyn NodeRules, buf: &mut [u8]) -> Result<(), StoreError> {
        let known = self.known()?;
        // From here on the flash changes: what it holds is known again only
        // once the copy is whole.
        self.known = None;
        let slot = match known.newest {
            Some(newest) => 1 - newest,
            None => 0,
        };
        let generation = known.highest.wrapping_add(1);
        let mut nodes = NodeMap::splat(NodeRecord::default());
        for (node, record) in nodes.iter_mut() {
            let len = rules.snapshot(node, buf)?;
            let bytes = buf.get(..len).ok_or(StoreError::TooLarge)?;
            *record = NodeRecord {
                len: u16::try_from(len).map_err(|_| StoreError::TooLarge)?,
                crc: crc32(bytes),
            };
            if record.parts() > MAX_PARTS {
                return Err(StoreError::TooLarge);
            }
            self.write_node(slot, generation, node, bytes)?;
        }
        let commit = Commit {
            generation,
            encoding: RULES_ENCODING,
            layout: rules.layout(),
            nodes,
        };
        block_on(
            self.map
                .store_item(&mut item().0, &commit_key(slot), &commit),
        )
        .map_err(map_error)?;
        self.known = Some(Known {
            newest: Some(slot),
            highest: generation,
        });
        Ok(())
    }

    /// # Errors
    ///
    /// For the newest commit of another record format,
    /// [`StoreError::Format`]; for the newest intact copy, when it was
    /// of another rules encoding, [`StoreError::Version`], for
    /// another numeric type or other capacities, [`StoreError::Numeric`] or
    /// [`StoreError::Capacity`], when a node is longer than `buf`,
    /// [`StoreError::TooLarge`], and when a node does not check,
    /// [`StoreError::Decode`]. [`StoreError::Flash`] or
    /// [`StoreError::Corrupted`] when the flash or the map fail, and
    /// [`StoreError::Flash`] too when a node reads back other bytes than
    /// those checked.
    fn load(&mut self, rules: &mut dyn NodeRules, buf: &mut [u8]) -> Result<bool, StoreError> {
        self.known = None;
        let (known, found) = self.scan()?;
        self.known = Some(known);
        let (slot, commit) = match (known.newest, found) {
            (_, Some(Found::Foreign { format, .. })) => {
                return Err(StoreError::Format { found: format })
            }
            (Some(slot), Some(Found::Commit(commit))) => (slot, commit),
            _ => return Ok(false),
        };
        if commit.encoding != RULES_ENCODING {
            return Err(StoreError::Version {
                found: commit.encoding,
            });
        }
        let layout = rules.layout();
        if commit.layout.numeric != layout.numeric {
            return Err(StoreError::Numeric);
        }
        if commit.layout.capacities != layout.capacities {
            return Err(StoreError::Capacity);
        }
        // Every node checked before any is restored.
        for restoring in [false, true] {
            for (node, record) in commit.nodes.iter() {
                let len = usize::from(record.len);
                let into = buf.get_mut(..len).ok_or(StoreError::TooLarge)?;
                if !self.read_node(slot, &commit, node, Some(&mut *into))? {
                    return Err(StoreError::Flash);
                }
                if restoring {
                    rules.restore(node, into)?;
                } else {
                    rules.check(node, into)?;
                }
            }
        }
        Ok(true)
    }
}
