//! The link firmware's log, shown on the host.
//!
//! The link program of `firmware-stub` logs with `defmt` over semihosting, so
//! under QEMU (`-semihosting-config enable=on,target=native`) its log is a
//! stream of defmt frames on QEMU's stdout. The frames carry indices into a
//! table of format strings that stays in the firmware's ELF; [`TargetLog`]
//! reads that table (with `defmt-decoder`) and turns the stream into lines
//! such as
//! `INFO  boot: firmware-stub 0.1.0, i16f16, ... (firmware-stub/src/bin/link/main.rs:43)`.
//! [`spawn_printer`] does that on a thread for a QEMU child's stdout.
//!
//! The other programs (`self-test`, `measure`, `uart-echo`, `fault`) print
//! plain text instead; read their stdout as it is.
//!
//! ```no_run
//! use std::path::Path;
//! use std::process::{Command, Stdio};
//!
//! let elf = Path::new("target/thumb/elf/firmware-stub-i16f16.elf");
//! let mut qemu = Command::new("qemu-system-arm")
//!     .args(["-machine", "mps2-an386", "-nographic", "-monitor", "none"])
//!     .args(["-semihosting-config", "enable=on,target=native"])
//!     .arg("-kernel")
//!     .arg(elf)
//!     .stdout(Stdio::piped())
//!     .spawn()?;
//! let stdout = qemu.stdout.take().expect("piped");
//! // Lines `target: INFO  boot: ...` on stderr until QEMU exits.
//! let printer = target_link::log::spawn_printer(stdout, elf, std::io::stderr())?;
//! qemu.wait()?;
//! printer.join().expect("the printer does not panic")?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use defmt_decoder::{DecodeError, Encoding, Frame, Locations, Table};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

/// Why a firmware's log cannot be decoded.
#[derive(Debug, thiserror::Error)]
pub enum TargetLogError {
    /// The ELF file could not be read.
    #[error("{path}: cannot read the firmware ELF: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: io::Error,
    },
    /// The bytes are not an ELF, or its defmt table is broken or of a defmt
    /// version this decoder does not know.
    #[error("cannot read a defmt table from the ELF: {0}")]
    Elf(String),
    /// The ELF has no `.defmt` section: a firmware that does not log with
    /// defmt (or was linked without `-Tdefmt.x`).
    #[error("the ELF has no defmt table (a firmware without defmt, or linked without defmt.x)")]
    NoTable,
}

/// Decodes a firmware's defmt stream into text lines, given its ELF.
pub struct TargetLog {
    table: Table,
    /// Source locations of the log statements (empty without debug info).
    locations: Locations,
    /// Locations under this directory (the working directory) are shown
    /// relative to it.
    base: PathBuf,
    /// Bytes received that do not make a whole frame yet.
    pending: Vec<u8>,
}

impl std::fmt::Debug for TargetLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TargetLog")
            .field("encoding", &self.table.encoding())
            .field("locations", &self.locations.len())
            .field("pending", &self.pending.len())
            .finish()
    }
}

impl TargetLog {
    /// Reads the defmt table (and the log statements' source locations, when
    /// the ELF has debug info) from the firmware's ELF bytes.
    pub fn from_elf(elf: &[u8]) -> Result<Self, TargetLogError> {
        let table = Table::parse(elf)
            .map_err(|e| TargetLogError::Elf(format!("{e:#}")))?
            .ok_or(TargetLogError::NoTable)?;
        // Locations are a nicety: a stripped ELF still decodes.
        let locations = table.get_locations(elf).unwrap_or_default();
        Ok(Self {
            table,
            locations,
            base: std::env::current_dir().unwrap_or_default(),
            pending: Vec::new(),
        })
    }

    /// [`TargetLog::from_elf`], or `None` for an ELF without a defmt table
    /// or with an empty one: a program that prints text.
    pub fn from_elf_if_any(elf: &[u8]) -> Result<Option<Self>, TargetLogError> {
        match Self::from_elf(elf) {
            Ok(log) if log.table.is_empty() => Ok(None),
            Ok(log) => Ok(Some(log)),
            Err(TargetLogError::NoTable) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Shows locations under `base` relative to it (by default the working
    /// directory).
    pub fn with_base(self, base: PathBuf) -> Self {
        Self { base, ..self }
    }

    /// [`TargetLog::from_elf`] on the ELF file at `path`.
    pub fn from_elf_file(path: &Path) -> Result<Self, TargetLogError> {
        let elf = std::fs::read(path).map_err(|source| TargetLogError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::from_elf(&elf)
    }

    /// Takes the next bytes of the stream (any split is fine) and returns a
    /// line for every frame they complete: `LEVEL message (file:line)`.
    /// Bytes that are not a frame give a line saying so, never a panic; the
    /// usual encoding (rzCOBS) then picks up again at the next frame.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<String> {
        self.pending.extend_from_slice(bytes);
        let mut lines = Vec::new();
        if self.table.encoding() == Encoding::Rzcobs {
            // Frames end with a 0x00; decode each whole one on its own.
            while let Some(end) = self.pending.iter().position(|&b| b == 0) {
                let frame: Vec<u8> = self.pending.drain(..=end).collect();
                if frame.len() == 1 {
                    continue;
                }
                let mut stream = self.table.new_stream_decoder();
                stream.received(&frame);
                lines.push(match stream.decode() {
                    Ok(frame) => line(&frame, &self.locations, &self.base),
                    Err(_) => format!("(not a defmt frame: {} bytes)", frame.len() - 1),
                });
            }
        } else {
            // Raw (or an encoding newer than this code): frames back to back,
            // with nothing to resynchronise on after a bad one.
            while !self.pending.is_empty() {
                match self.table.decode(&self.pending) {
                    Ok((frame, used)) => {
                        lines.push(line(&frame, &self.locations, &self.base));
                        self.pending.drain(..used);
                    }
                    Err(DecodeError::UnexpectedEof) => break,
                    Err(DecodeError::Malformed) => {
                        lines.push(format!(
                            "(not a defmt frame: {} bytes dropped)",
                            self.pending.len()
                        ));
                        self.pending.clear();
                    }
                }
            }
        }
        lines
    }

    /// Bytes received that do not make a whole frame yet.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }
}

/// One frame as a line.
fn line(frame: &Frame<'_>, locations: &Locations, base: &Path) -> String {
    let mut line = String::new();
    if let Some(timestamp) = frame.display_timestamp() {
        line.push_str(&format!("{timestamp} "));
    }
    if let Some(level) = frame.level() {
        line.push_str(&format!("{:<5} ", level.as_str().to_uppercase()));
    }
    line.push_str(&frame.display_message().to_string());
    if let Some(location) = locations.get(&frame.index()) {
        let file = location.file.strip_prefix(base).unwrap_or(&location.file);
        line.push_str(&format!(" ({}:{})", file.display(), location.line));
    }
    line
}

/// Decodes the firmware log read from `reader` (QEMU's stdout) on a new
/// thread and writes each line to `sink` as `target: LINE`, until `reader`
/// ends (QEMU exited). The ELF is read here, so a bad one is an error now,
/// not on the thread; the thread returns the first read or write error.
/// Pass `std::io::stderr()` to show the log next to the host's own output.
pub fn spawn_printer(
    reader: impl Read + Send + 'static,
    elf: &Path,
    sink: impl Write + Send + 'static,
) -> Result<JoinHandle<io::Result<()>>, TargetLogError> {
    let log = TargetLog::from_elf_file(elf)?;
    Ok(std::thread::Builder::new()
        .name("target-log".into())
        .spawn(move || print(reader, log, sink))
        .expect("the OS starts a thread"))
}

fn print(mut reader: impl Read, mut log: TargetLog, mut sink: impl Write) -> io::Result<()> {
    let mut buf = [0u8; 512];
    // After a write error the reader is still drained: a full pipe would
    // stall the firmware's semihosting writes, and with them the link.
    let mut written = Ok(());
    loop {
        let count = match reader.read(&mut buf) {
            Ok(0) => break,
            Ok(count) => count,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return written.and(Err(e)),
        };
        let lines = log.feed(&buf[..count]);
        if written.is_ok() {
            written = write_lines(&mut sink, &lines);
        }
    }
    written?;
    if log.pending() > 0 {
        writeln!(
            sink,
            "target: (log ended inside a frame: {} bytes)",
            log.pending()
        )?;
    }
    sink.flush()
}

/// Writes decoded log lines with the `target: ` prefix on every line.
fn write_lines(sink: &mut impl Write, lines: &[String]) -> io::Result<()> {
    for line in lines {
        // A message may hold newlines: every line gets the prefix.
        for part in line.lines() {
            writeln!(sink, "target: {part}")?;
        }
    }
    sink.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use object::write::{Object, Symbol, SymbolSection};
    use object::{
        Architecture, BinaryFormat, Endianness, SectionKind, SymbolFlags, SymbolKind, SymbolScope,
    };
    use std::sync::{Arc, Mutex};

    /// A relocatable ARM ELF; with `encoding`, a `.defmt` table holding
    /// `entries` (index, tag, format string) as defmt's macros emit them.
    fn elf(encoding: Option<&str>, entries: &[(u64, &str, &str)]) -> Vec<u8> {
        let mut object = Object::new(BinaryFormat::Elf, Architecture::Arm, Endianness::Little);
        let text = object.add_section(Vec::new(), b".text".to_vec(), SectionKind::Text);
        object.append_section_data(text, &[0; 4], 4);
        fn symbol(object: &mut Object, name: String, value: u64, section: SymbolSection) {
            object.add_symbol(Symbol {
                name: name.into_bytes(),
                value,
                size: 0,
                kind: SymbolKind::Data,
                scope: SymbolScope::Linkage,
                weak: false,
                section,
                flags: SymbolFlags::None,
            });
        }
        symbol(&mut object, "main".into(), 0, SymbolSection::Section(text));
        let Some(encoding) = encoding else {
            return object.write().unwrap();
        };
        let defmt = object.add_section(Vec::new(), b".defmt".to_vec(), SectionKind::Other);
        object.append_section_data(defmt, &[0; 16], 1);
        for &(index, tag, data) in entries {
            let name = serde_json::json!({
                "package": "firmware-stub",
                "tag": tag,
                "data": data,
                "disambiguator": index.to_string(),
                "crate_name": "firmware_stub",
            });
            symbol(
                &mut object,
                name.to_string(),
                index,
                SymbolSection::Section(defmt),
            );
        }
        symbol(
            &mut object,
            "_defmt_version_ = 4".into(),
            0,
            SymbolSection::Absolute,
        );
        symbol(
            &mut object,
            format!("_defmt_encoding_ = {encoding}"),
            0,
            SymbolSection::Absolute,
        );
        object.write().unwrap()
    }

    const ENTRIES: &[(u64, &str, &str)] = &[
        (1, "defmt_info", "boot: {=str}, {=u16} classifiers"),
        (2, "defmt_warn", "refused seq {=u16}"),
        (3, "defmt_println", "plain"),
    ];

    /// A raw frame: the entry's index, then its arguments (a `str` is its
    /// length as a `u32`, then its bytes).
    fn frame(index: u16, args: &[u8]) -> Vec<u8> {
        [&index.to_le_bytes()[..], args].concat()
    }

    #[test]
    fn an_elf_without_a_defmt_table_is_a_typed_error() {
        let error = TargetLog::from_elf(&elf(None, &[])).unwrap_err();
        assert!(matches!(error, TargetLogError::NoTable), "{error}");
        assert!(error.to_string().contains("no defmt table"));
    }

    #[test]
    fn bytes_that_are_not_an_elf_are_a_typed_error() {
        let error = TargetLog::from_elf(b"\x7fELF but not really").unwrap_err();
        assert!(matches!(error, TargetLogError::Elf(_)), "{error}");
        let error = TargetLog::from_elf_file(Path::new("/nonexistent/firmware.elf")).unwrap_err();
        assert!(matches!(error, TargetLogError::Read { .. }), "{error}");
        assert!(error.to_string().contains("/nonexistent/firmware.elf"));
    }

    #[test]
    fn raw_frames_decode_to_lines_in_any_split() {
        let mut stream = frame(1, &[6, 0, 0, 0, b'i', b'1', b'6', b'f', b'1', b'6', 64, 0]);
        stream.extend(frame(2, &[7, 0]));
        stream.extend(frame(3, &[]));
        let expected = [
            "INFO  boot: i16f16, 64 classifiers",
            "WARN  refused seq 7",
            "plain",
        ];
        for split in 0..=stream.len() {
            let mut log = TargetLog::from_elf(&elf(Some("raw"), ENTRIES)).unwrap();
            let mut lines = log.feed(&stream[..split]);
            lines.extend(log.feed(&stream[split..]));
            assert_eq!(lines, expected, "split at {split}");
            assert_eq!(log.pending(), 0);
        }
    }

    /// `frame` rzCOBS-encoded as defmt's encoder does, delimiter included.
    fn rzcobs(frame: &[u8]) -> Vec<u8> {
        let (mut out, mut run, mut zeros) = (Vec::new(), 0u8, 0u8);
        for &byte in frame {
            if run < 7 {
                if byte == 0 {
                    zeros |= 1 << run;
                } else {
                    out.push(byte);
                }
                run += 1;
                if run == 7 && zeros != 0 {
                    out.push(zeros);
                    (run, zeros) = (0, 0);
                }
            } else if byte == 0 {
                out.push((run - 7) | 0x80);
                (run, zeros) = (0, 0);
            } else {
                out.push(byte);
                run += 1;
                if run == 134 {
                    out.push(0xff);
                    (run, zeros) = (0, 0);
                }
            }
        }
        match run {
            0 => {}
            1..=6 => out.push((zeros | (0xff << run)) & 0x7f),
            _ => out.push((run - 7) | 0x80),
        }
        out.push(0);
        out
    }

    #[test]
    fn rzcobs_frames_decode_and_garbage_never_panics() {
        let mut log = TargetLog::from_elf(&elf(Some("rzcobs"), ENTRIES)).unwrap();
        let boot = frame(1, &[6, 0, 0, 0, b'i', b'1', b'6', b'f', b'1', b'6', 64, 0]);
        let mut stream = vec![0]; // defmt's encoder starts with a delimiter
        stream.extend(rzcobs(&boot));
        stream.extend(rzcobs(&frame(2, &[0, 1])));
        for split in 0..=stream.len() {
            let mut lines = log.feed(&stream[..split]);
            lines.extend(log.feed(&stream[split..]));
            assert_eq!(
                lines,
                [
                    "INFO  boot: i16f16, 64 classifiers",
                    "WARN  refused seq 256"
                ],
                "split at {split}"
            );
        }
        let mut rng = lcs_nostd::Xoshiro128::from_u64(3);
        for _ in 0..2000 {
            let len = rng.below(40) as usize;
            let bytes: Vec<u8> = (0..len).map(|_| rng.next_word() as u8).collect();
            for line in log.feed(&bytes) {
                assert!(!line.is_empty());
            }
        }
        // After the garbage's last delimiter, a frame decodes again.
        let mut lines = log.feed(&[0]);
        lines.extend(log.feed(&rzcobs(&frame(3, &[]))));
        assert_eq!(lines.last().map(String::as_str), Some("plain"));
        assert_eq!(log.pending(), 0);
    }

    #[test]
    fn raw_garbage_is_dropped_with_a_line() {
        let mut raw = TargetLog::from_elf(&elf(Some("raw"), ENTRIES)).unwrap();
        assert_eq!(
            raw.feed(&[0xff, 0xff, 1, 2, 3]),
            ["(not a defmt frame: 5 bytes dropped)"]
        );
        assert_eq!(raw.feed(&frame(3, &[])), ["plain"]);
    }

    #[test]
    fn the_printer_prefixes_lines_and_reports_a_cut_frame() {
        #[derive(Clone, Default)]
        struct Shared(Arc<Mutex<Vec<u8>>>);
        impl Write for Shared {
            fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
                self.0.lock().unwrap().write(bytes)
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let dir = std::env::temp_dir().join(format!("target-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("firmware.elf");
        std::fs::write(&path, elf(Some("raw"), ENTRIES)).unwrap();
        let mut stream = frame(2, &[9, 0]);
        stream.push(1); // half of the next frame's index
        let sink = Shared::default();
        let printer = spawn_printer(io::Cursor::new(stream), &path, sink.clone()).unwrap();
        printer.join().unwrap().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let text = String::from_utf8(sink.0.lock().unwrap().clone()).unwrap();
        assert_eq!(
            text,
            "target: WARN  refused seq 9\ntarget: (log ended inside a frame: 1 bytes)\n"
        );
    }
}
