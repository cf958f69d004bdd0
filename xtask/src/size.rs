//! Flash and static RAM of an ELF, from `arm-none-eabi-size -B` (Berkeley
//! format: "text" is code, vector table and .rodata): flash = text + data
//! (initialisers are stored in flash), static RAM = data + bss; the stack is
//! not included. A board without a flash controller keeps the rule store's
//! flash in RAM, section `.flash_ram` (`arm-none-eabi-size -A`), which
//! Berkeley counts in bss: it is taken out of bss and reported apart, since
//! it stands in for the flash a real MCU has.

use crate::error::{bail, Context, Result};
use std::path::Path;
use std::process::Command;

/// One ELF's Berkeley sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

impl Sizes {
    /// Bytes in flash: text + data.
    pub fn flash(&self) -> u64 {
        self.text + self.data
    }

    /// Bytes of static RAM: data + bss.
    pub fn ram(&self) -> u64 {
        self.data + self.bss
    }

    /// Reads `arm-none-eabi-size -B` output: a header, then
    /// `text data bss dec hex filename`; the last line counts.
    pub fn parse(output: &str) -> Result<Self> {
        let Some(line) = output.lines().rev().find(|l| !l.trim().is_empty()) else {
            bail!("arm-none-eabi-size printed nothing");
        };
        let numbers: Vec<u64> = line
            .split_whitespace()
            .take(3)
            .map_while(|field| field.parse().ok())
            .collect();
        let [text, data, bss] = numbers[..] else {
            bail!("unexpected arm-none-eabi-size line {line:?}");
        };
        Ok(Sizes {
            text,
            data,
            bss,
            flash_ram: 0,
        })
    }

    /// Reads the size of `.flash_ram` from `arm-none-eabi-size -A` output
    /// (`section size addr` lines); 0 when there is none.
    pub fn flash_ram_of(sysv: &str) -> Result<u64> {
        let Some(line) = sysv
            .lines()
            .find(|l| l.split_whitespace().next() == Some(".flash_ram"))
        else {
            return Ok(0);
        };
        match line.split_whitespace().nth(1).map(str::parse) {
            Some(Ok(size)) => Ok(size),
            _ => bail!("unexpected arm-none-eabi-size -A line {line:?}"),
        }
    }

    /// Runs `arm-none-eabi-size -B` (and `-A`, for the RAM flash) on
    /// `elf`; returns the Berkeley output and the sizes.
    pub fn of_elf(elf: &Path) -> Result<(String, Self)> {
        let text = size(elf, "-B")?;
        let mut sizes = Self::parse(&text)?;
        sizes.flash_ram = Self::flash_ram_of(&size(elf, "-A")?)?;
        sizes.bss = sizes.bss.saturating_sub(sizes.flash_ram);
        Ok((text, sizes))
    }
}

/// The output of `arm-none-eabi-size FORMAT elf`.
fn size(elf: &Path, format: &str) -> Result<String> {
    let out = Command::new("arm-none-eabi-size")
        .arg(format)
        .arg(elf)
        .output()
        .context(|| {
            "cannot run arm-none-eabi-size (apt-get install binutils-arm-none-eabi)".into()
        })?;
    if !out.status.success() {
        bail!(
            "arm-none-eabi-size {}: {}",
            elf.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn berkeley_output_parses() {
        let output = "   text\t   data\t    bss\t    dec\t    hex\tfilename\n  \
                      54352\t      8\t  15092\t  69452\t  10f4c\ttarget/thumb/elf/firmware-stub-i16f16.elf\n";
        let sizes = Sizes::parse(output).unwrap();
        assert_eq!(
            sizes,
            Sizes {
                text: 54352,
                data: 8,
                bss: 15092,
                flash_ram: 0,
            }
        );
        assert_eq!(sizes.flash(), 54360);
        assert_eq!(sizes.ram(), 15100);
    }

    #[test]
    fn the_ram_flash_is_read_from_the_section_list() {
        let sysv = "firmware-stub-i16f16.elf  :\nsection      size        addr\n\
                    .bss        12988   536870912\n.flash_ram  16404   536883900\n";
        assert_eq!(Sizes::flash_ram_of(sysv).unwrap(), 16404);
        assert_eq!(Sizes::flash_ram_of(".bss 12988 536870912\n").unwrap(), 0);
        assert!(Sizes::flash_ram_of(".flash_ram lots\n").is_err());
    }

    #[test]
    fn other_output_is_an_error() {
        assert!(Sizes::parse("").is_err());
        assert!(Sizes::parse("   text\t   data\t    bss\t    dec\t    hex\tfilename\n").is_err());
        assert!(Sizes::parse("12 34\n").is_err());
    }
}
