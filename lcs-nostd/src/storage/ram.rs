//! A NOR flash in RAM that can lose power at any step.

use embedded_storage_async::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};

/// Bytes of a flash word: the unit of reads and writes.
const WORD: usize = 4;

/// How the power fails at the step it is cut at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cut {
    /// The step does not happen.
    Before,
    /// The step happens in part, as on a NOR flash whose supply drops
    /// mid-operation: a word write programs only the zero bits at even
    /// positions, a page erase erases only the words at even offsets.
    Torn,
}

/// What [`RamFlash`] refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RamFlashError {
    /// Outside the flash, or an erase that ends before it starts.
    OutOfBounds,
    /// A read or write not on word boundaries, or an erase not on page
    /// boundaries.
    NotAligned,
    /// A write to a word that is not erased (a NOR word is written once
    /// between erases).
    NotErased,
    /// The power is off: it was cut, and [`RamFlash::power_on`] was not
    /// called since.
    PowerOff,
}

impl NorFlashError for RamFlashError {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            Self::OutOfBounds => NorFlashErrorKind::OutOfBounds,
            Self::NotAligned => NorFlashErrorKind::NotAligned,
            Self::NotErased | Self::PowerOff => NorFlashErrorKind::Other,
        }
    }
}

/// A NOR flash of `BYTES` bytes in pages of `PAGE` bytes, held in RAM:
/// words of 4 bytes, a write only clears bits and only to an erased word,
/// an erase sets a whole page to `0xFF`.
///
/// It survives nothing: it is the flash of a board without a flash
/// controller (the firmware on QEMU `mps2-an386`), which exercises the
/// store's code, and the flash of the host tests, which cut the power at a
/// chosen *step*, one word written or one page erased
/// ([`RamFlash::cut_after`]).
///
/// ```
/// use lcs_nostd::storage::{Cut, RamFlash};
///
/// let mut flash = RamFlash::<4096, 1024>::new();
/// flash.cut_after(1, Cut::Before);
/// // The first word is written, the second is not: the power is off.
/// let written = embassy_futures::block_on(embedded_storage_async::nor_flash::NorFlash::write(
///     &mut flash, 0, &[0; 8],
/// ));
/// assert!(written.is_err() && flash.is_off());
/// assert_eq!(flash.as_bytes()[..8], [0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF]);
/// ```
#[derive(Clone)]
pub struct RamFlash<const BYTES: usize, const PAGE: usize> {
    bytes: [u8; BYTES],
    steps: u32,
    erases: u32,
    cut: Option<(u32, Cut)>,
    off: bool,
}

impl<const BYTES: usize, const PAGE: usize> core::fmt::Debug for RamFlash<BYTES, PAGE> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RamFlash")
            .field("bytes", &BYTES)
            .field("page", &PAGE)
            .field("steps", &self.steps)
            .field("erases", &self.erases)
            .field("cut", &self.cut)
            .field("off", &self.off)
            .finish()
    }
}

impl<const BYTES: usize, const PAGE: usize> Default for RamFlash<BYTES, PAGE> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const BYTES: usize, const PAGE: usize> RamFlash<BYTES, PAGE> {
    /// Pages of whole words, and a whole number of pages.
    const GEOMETRY: () = assert!(
        PAGE > 0 && PAGE.is_multiple_of(WORD) && BYTES.is_multiple_of(PAGE),
        "RamFlash: PAGE must be a multiple of 4 and BYTES a multiple of PAGE"
    );

    /// An erased flash, powered.
    pub const fn new() -> Self {
        let () = Self::GEOMETRY;
        Self {
            bytes: [0xFF; BYTES],
            steps: 0,
            erases: 0,
            cut: None,
            off: false,
        }
    }

    /// The flash's bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The flash's bytes, to corrupt them.
    pub fn as_bytes_mut(&mut self) -> &mut [u8] {
        &mut self.bytes
    }

    /// Steps done since the flash was made: words written and pages erased.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Pages erased since the flash was made (whole or torn).
    pub fn erases(&self) -> u32 {
        self.erases
    }

    /// The next `steps` steps happen; at the one after, the power fails
    /// `how`, and every operation fails with [`RamFlashError::PowerOff`]
    /// until [`RamFlash::power_on`].
    pub fn cut_after(&mut self, steps: u32, how: Cut) {
        self.cut = Some((steps, how));
    }

    /// Whether the power is off.
    pub fn is_off(&self) -> bool {
        self.off
    }

    /// Power back on, with no cut pending: a reboot.
    pub fn power_on(&mut self) {
        self.off = false;
        self.cut = None;
    }

    /// Counts one step; `Some` when the power fails at it.
    fn step(&mut self) -> Option<Cut> {
        self.steps = self.steps.saturating_add(1);
        match &mut self.cut {
            Some((0, how)) => {
                let how = *how;
                self.cut = None;
                self.off = true;
                Some(how)
            }
            Some((left, _)) => {
                *left -= 1;
                None
            }
            None => None,
        }
    }

    /// The byte range of an access, checked.
    fn range(
        &self,
        offset: u32,
        len: usize,
        align: usize,
    ) -> Result<core::ops::Range<usize>, RamFlashError> {
        if self.off {
            return Err(RamFlashError::PowerOff);
        }
        let start = usize::try_from(offset).map_err(|_| RamFlashError::OutOfBounds)?;
        let end = start.checked_add(len).ok_or(RamFlashError::OutOfBounds)?;
        if end > BYTES {
            return Err(RamFlashError::OutOfBounds);
        }
        if !start.is_multiple_of(align) || !len.is_multiple_of(align) {
            return Err(RamFlashError::NotAligned);
        }
        Ok(start..end)
    }
}

impl<const BYTES: usize, const PAGE: usize> ErrorType for RamFlash<BYTES, PAGE> {
    type Error = RamFlashError;
}

impl<const BYTES: usize, const PAGE: usize> ReadNorFlash for RamFlash<BYTES, PAGE> {
    const READ_SIZE: usize = WORD;

    async fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), RamFlashError> {
        let range = self.range(offset, bytes.len(), WORD)?;
        bytes.copy_from_slice(&self.bytes[range]);
        Ok(())
    }

    fn capacity(&self) -> usize {
        BYTES
    }
}

impl<const BYTES: usize, const PAGE: usize> NorFlash for RamFlash<BYTES, PAGE> {
    const WRITE_SIZE: usize = WORD;
    const ERASE_SIZE: usize = PAGE;

    async fn erase(&mut self, from: u32, to: u32) -> Result<(), RamFlashError> {
        let len = to.checked_sub(from).ok_or(RamFlashError::OutOfBounds)?;
        let range = self.range(from, len as usize, PAGE)?;
        for start in range.step_by(PAGE) {
            let cut = self.step();
            self.erases = self.erases.saturating_add(1);
            let page = &mut self.bytes[start..start + PAGE];
            match cut {
                None => page.fill(0xFF),
                Some(Cut::Before) => return Err(RamFlashError::PowerOff),
                Some(Cut::Torn) => {
                    for word in page.chunks_exact_mut(WORD).step_by(2) {
                        word.fill(0xFF);
                    }
                    return Err(RamFlashError::PowerOff);
                }
            }
        }
        Ok(())
    }

    async fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), RamFlashError> {
        let range = self.range(offset, bytes.len(), WORD)?;
        for (at, word) in range.step_by(WORD).zip(bytes.chunks_exact(WORD)) {
            if self.bytes[at..at + WORD].iter().any(|&b| b != 0xFF) {
                return Err(RamFlashError::NotErased);
            }
            let cut = self.step();
            let target = &mut self.bytes[at..at + WORD];
            match cut {
                None => target.copy_from_slice(word),
                Some(Cut::Before) => return Err(RamFlashError::PowerOff),
                Some(Cut::Torn) => {
                    // Only the even bits that should become 0 do.
                    for (t, &w) in target.iter_mut().zip(word) {
                        *t &= w | 0xAA;
                    }
                    return Err(RamFlashError::PowerOff);
                }
            }
        }
        Ok(())
    }
}
