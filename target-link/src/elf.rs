//! The firmware's ELF files: reading them, and the board note a
//! firmware-stub program carries (section `.firmware_board`, written by
//! the firmware's `board_note!`), which names where it runs (a QEMU
//! machine, or a probe-rs chip for real hardware) and the core clock its
//! SysTick counts.

use std::path::{Path, PathBuf};

/// Why an ELF or its board note could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ElfError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not an ELF, or its board note's section is unreadable.
    #[error("{path}: not an ELF ({why})")]
    NotElf {
        /// The file.
        path: PathBuf,
        /// What the ELF reader said.
        why: String,
    },
    /// The board note does not say where the board runs, or its clock.
    #[error(
        "{path}: board note {text:?}: want qemu-machine=... or probe-rs-chip=..., \
         and core-clock-hz=..."
    )]
    BadNote {
        /// The file.
        path: PathBuf,
        /// The note.
        text: String,
    },
    /// The ELF has no board note.
    #[error("{0}: no board note (.firmware_board): not a firmware-stub program?")]
    NoNote(PathBuf),
}

/// Reads the ELF file at `path`.
pub fn read(path: &Path) -> Result<Vec<u8>, ElfError> {
    std::fs::read(path).map_err(|source| ElfError::Read {
        path: path.to_owned(),
        source,
    })
}

/// What a firmware's board note says (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoardNote {
    /// Where the board runs: under QEMU, or on the hardware through probe-rs.
    pub runs_on: RunsOn,
    /// The core clock SysTick counts, in Hz.
    pub core_clock_hz: u64,
}

/// Where a board runs, from its board note.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunsOn {
    /// QEMU's `-machine` (`qemu-machine=`).
    Qemu(String),
    /// Real hardware, flashed and run by probe-rs with this `--chip`
    /// (`probe-rs-chip=`); `board=` names the firmware's board, if given.
    Hardware {
        /// The probe-rs chip, such as `nRF52833_xxAA`.
        chip: String,
        /// The firmware's board (its `board-*` feature without the prefix).
        board: Option<String>,
    },
}

impl BoardNote {
    /// The section's text: `qemu-machine=M core-clock-hz=N`, or
    /// `board=B probe-rs-chip=C core-clock-hz=N` for real hardware; fields in
    /// any order, unknown ones ignored. `None` if it says neither where the
    /// board runs nor a clock.
    pub fn parse(text: &str) -> Option<Self> {
        let mut machine = None;
        let mut chip = None;
        let mut board = None;
        let mut clock = None;
        for field in text.split_whitespace() {
            match field.split_once('=') {
                Some(("qemu-machine", value)) => machine = Some(value.to_string()),
                Some(("probe-rs-chip", value)) => chip = Some(value.to_string()),
                Some(("board", value)) => board = Some(value.to_string()),
                Some(("core-clock-hz", value)) => clock = Some(value.parse::<u64>().ok()?),
                _ => {}
            }
        }
        let runs_on = match (machine, chip) {
            (Some(machine), None) => RunsOn::Qemu(machine),
            (None, Some(chip)) => RunsOn::Hardware { chip, board },
            _ => return None,
        };
        match clock {
            Some(core_clock_hz) if core_clock_hz > 0 => Some(BoardNote {
                runs_on,
                core_clock_hz,
            }),
            _ => None,
        }
    }

    /// The board note of `elf`, the contents of the file at `path`; `None`
    /// if it has none.
    pub fn of_elf(path: &Path, elf: &[u8]) -> Result<Option<Self>, ElfError> {
        use object::{Object, ObjectSection};
        let not_elf = |e: object::Error| ElfError::NotElf {
            path: path.to_owned(),
            why: e.to_string(),
        };
        let file = object::File::parse(elf).map_err(not_elf)?;
        let Some(section) = file.section_by_name(".firmware_board") else {
            return Ok(None);
        };
        let text = String::from_utf8_lossy(section.data().map_err(not_elf)?);
        match Self::parse(&text) {
            Some(note) => Ok(Some(note)),
            None => Err(ElfError::BadNote {
                path: path.to_owned(),
                text: text.into_owned(),
            }),
        }
    }

    /// The board note of the ELF file at `path`, which must have one.
    pub fn of_elf_file(path: &Path) -> Result<Self, ElfError> {
        Self::of_elf(path, &read(path)?)?.ok_or_else(|| ElfError::NoNote(path.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_notes_parse() {
        assert_eq!(
            BoardNote::parse("qemu-machine=mps2-an386 core-clock-hz=25000000\n"),
            Some(BoardNote {
                runs_on: RunsOn::Qemu("mps2-an386".into()),
                core_clock_hz: 25_000_000
            })
        );
        assert_eq!(
            BoardNote::parse("core-clock-hz=16000000 later=1 qemu-machine=microbit")
                .unwrap()
                .runs_on,
            RunsOn::Qemu("microbit".into())
        );
        assert_eq!(
            BoardNote::parse(
                "board=microbit-v2 probe-rs-chip=nRF52833_xxAA core-clock-hz=64000000"
            ),
            Some(BoardNote {
                runs_on: RunsOn::Hardware {
                    chip: "nRF52833_xxAA".into(),
                    board: Some("microbit-v2".into())
                },
                core_clock_hz: 64_000_000
            })
        );
        assert_eq!(BoardNote::parse("qemu-machine=microbit"), None);
        assert_eq!(
            BoardNote::parse("qemu-machine=x probe-rs-chip=y core-clock-hz=1"),
            None
        );
        assert_eq!(BoardNote::parse("qemu-machine=x core-clock-hz=fast"), None);
        assert_eq!(BoardNote::parse("qemu-machine=x core-clock-hz=0"), None);
    }

    #[test]
    fn a_file_that_is_not_an_elf_is_an_error() {
        let error = BoardNote::of_elf(Path::new("fw.elf"), b"not an elf").unwrap_err();
        assert!(matches!(error, ElfError::NotElf { .. }), "{error}");
        assert!(error.to_string().starts_with("fw.elf: not an ELF"));
        assert!(matches!(
            BoardNote::of_elf_file(Path::new("/nonexistent/fw.elf")),
            Err(ElfError::Read { .. })
        ));
    }
}
