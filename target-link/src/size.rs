//! Flash and static RAM of an ELF, summed from its section headers as
//! `arm-none-eabi-size -B` (Berkeley) sums them, without running it: of the
//! sections loaded on the target, "text" is code and read-only data (the
//! vector table, .rodata), "data" is initialised writable data, "bss" is
//! zeroed. Flash = text + data (initialisers are stored in flash), static
//! RAM = data + bss; the stack is not included. A board without a flash
//! controller keeps the rule store's flash in RAM, section `.flash_ram`,
//! which is zeroed data: it is taken out of bss and reported apart, since
//! it stands in for the flash a real MCU has.

use crate::elf::{self, ElfError};
use object::{Object, ObjectSection, SectionFlags, SectionKind};
use std::path::Path;

/// One ELF's Berkeley sizes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sizes {
    /// Code, vector table and read-only data.
    pub text: u64,
    /// Initialised data.
    pub data: u64,
    /// Zeroed data, without the RAM flash.
    pub bss: u64,
    /// The rule store's RAM flash, `.flash_ram` (0 for a board with flash).
    pub flash_ram: u64,
}

/// ELF section flags: loaded on the target, writable, code.
const SHF_WRITE: u64 = object::elf::SHF_WRITE as u64;
const SHF_ALLOC: u64 = object::elf::SHF_ALLOC as u64;
const SHF_EXECINSTR: u64 = object::elf::SHF_EXECINSTR as u64;

impl Sizes {
    /// Bytes in flash: text + data.
    pub fn flash(&self) -> u64 {
        self.text + self.data
    }

    /// Bytes of static RAM: data + bss.
    pub fn ram(&self) -> u64 {
        self.data + self.bss
    }

    /// The sizes of `elf`, the contents of the file at `path`.
    pub fn of(path: &Path, elf: &[u8]) -> Result<Self, ElfError> {
        let file = object::File::parse(elf).map_err(|e| ElfError::NotElf {
            path: path.to_owned(),
            why: e.to_string(),
        })?;
        let mut sizes = Sizes::default();
        for section in file.sections() {
            let SectionFlags::Elf { sh_flags } = section.flags() else {
                continue;
            };
            if sh_flags & SHF_ALLOC == 0 {
                continue;
            }
            let size = section.size();
            let zeroed = matches!(
                section.kind(),
                SectionKind::UninitializedData | SectionKind::UninitializedTls
            );
            if sh_flags & SHF_WRITE == 0 || sh_flags & SHF_EXECINSTR != 0 {
                sizes.text += size;
            } else if !zeroed {
                sizes.data += size;
            } else if section.name() == Ok(".flash_ram") {
                sizes.flash_ram += size;
            } else {
                sizes.bss += size;
            }
        }
        Ok(sizes)
    }

    /// The sizes of the ELF file at `path`.
    pub fn of_elf(path: &Path) -> Result<Self, ElfError> {
        Self::of(path, &elf::read(path)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use object::write::Object as Writer;
    use object::{Architecture, BinaryFormat, Endianness};

    /// An ARM ELF with sections of each kind, named and sized as given.
    fn elf(sections: &[(&str, SectionKind, u64)]) -> Vec<u8> {
        let mut object = Writer::new(BinaryFormat::Elf, Architecture::Arm, Endianness::Little);
        for &(name, kind, size) in sections {
            let id = object.add_section(Vec::new(), name.as_bytes().to_vec(), kind);
            if kind == SectionKind::UninitializedData {
                object.append_section_bss(id, size, 4);
            } else {
                object.append_section_data(id, &vec![0; size as usize], 4);
            }
        }
        object.write().unwrap()
    }

    #[test]
    fn sections_are_summed_as_berkeley_sums_them() {
        let bytes = elf(&[
            (".vector_table", SectionKind::ReadOnlyData, 192),
            (".text", SectionKind::Text, 61208),
            (".rodata", SectionKind::ReadOnlyData, 4672),
            (".data", SectionKind::Data, 8),
            (".bss", SectionKind::UninitializedData, 8168),
            (".flash_ram", SectionKind::UninitializedData, 16404),
            // Not loaded: the board note, the defmt table, debug info.
            (".firmware_board", SectionKind::Other, 45),
            (".debug_info", SectionKind::Debug, 844),
        ]);
        let sizes = Sizes::of(Path::new("fw.elf"), &bytes).unwrap();
        assert_eq!(
            sizes,
            Sizes {
                text: 66072,
                data: 8,
                bss: 8168,
                flash_ram: 16404,
            }
        );
        assert_eq!(sizes.flash(), 66080);
        assert_eq!(sizes.ram(), 8176);
    }

    #[test]
    fn a_file_that_is_not_an_elf_is_an_error() {
        let error = Sizes::of(Path::new("fw.elf"), b"text data bss").unwrap_err();
        assert!(matches!(error, ElfError::NotElf { .. }), "{error}");
    }
}
