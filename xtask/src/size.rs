//! Flash and static RAM of an ELF, from `arm-none-eabi-size -B` (Berkeley
//! format: "text" is code, vector table and .rodata): flash = text + data
//! (initialisers are stored in flash), static RAM = data + bss; the stack is
//! not included.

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
    /// Zeroed data.
    pub bss: u64,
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
        Ok(Sizes { text, data, bss })
    }

    /// Runs `arm-none-eabi-size -B` on `elf`; returns its output and the sizes.
    pub fn of_elf(elf: &Path) -> Result<(String, Self)> {
        let out = Command::new("arm-none-eabi-size")
            .arg("-B")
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
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let sizes = Self::parse(&text)?;
        Ok((text, sizes))
    }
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
                bss: 15092
            }
        );
        assert_eq!(sizes.flash(), 54360);
        assert_eq!(sizes.ram(), 15100);
    }

    #[test]
    fn other_output_is_an_error() {
        assert!(Sizes::parse("").is_err());
        assert!(Sizes::parse("   text\t   data\t    bss\t    dec\t    hex\tfilename\n").is_err());
        assert!(Sizes::parse("12 34\n").is_err());
    }
}
