//! Output files that are never half written: each is written to a temporary
//! file in the same directory, synced, and renamed over the old one, so at
//! every instant a path holds either the complete old file or the complete
//! new one. And output directories that are not silently reused:
//! [`claim_dir`] refuses a directory holding an earlier run's results unless
//! told to replace them.
//!
//! ```
//! use host_sim::output::AtomicFile;
//! use std::io::Write;
//!
//! let dir = std::env::temp_dir().join(format!("atomic-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("out.csv");
//! let mut file = AtomicFile::create(&path).unwrap();
//! writeln!(file, "a,b").unwrap();
//! assert!(!path.exists(), "nothing is visible before the commit");
//! file.commit().unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
//! ```

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file being written under a temporary name; [`AtomicFile::commit`]
/// renames it into place, dropping it uncommitted removes it.
pub struct AtomicFile {
    temporary: PathBuf,
    path: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing what will become `path`.
    pub fn create(path: &Path) -> io::Result<Self> {
        let name = path
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file path"))?;
        let mut temporary_name = std::ffi::OsString::from(".");
        temporary_name.push(name);
        temporary_name.push(format!(".tmp-{}", std::process::id()));
        let temporary = path.with_file_name(temporary_name);
        let file = File::create(&temporary)?;
        Ok(Self {
            temporary,
            path: path.to_owned(),
            file: Some(BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames the file into place. On failure the
    /// temporary file is removed and the old file stays.
    pub fn commit(mut self) -> io::Result<()> {
        let Some(file) = self.file.take() else {
            return Ok(());
        };
        let placed = file
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| file.sync_all())
            .and_then(|()| std::fs::rename(&self.temporary, &self.path));
        if let Err(error) = placed {
            let _ = std::fs::remove_file(&self.temporary);
            return Err(error);
        }
        // The rename itself lasts once the directory is on disk too.
        let dir = match self.path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        File::open(dir)?.sync_all()
    }
}

impl Write for AtomicFile {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        match &mut self.file {
            Some(file) => file.write(bytes),
            None => Err(io::Error::other("the file was committed")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.file {
            Some(file) => file.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Why an output directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path exists and is not a directory.
    #[error("{0}: not a directory")]
    NotADirectory(PathBuf),
    /// The directory holds results of an earlier run.
    #[error("{dir}: holds the results of an earlier run ({files})")]
    Occupied {
        /// The directory.
        dir: PathBuf,
        /// The files found, comma-separated.
        files: String,
    },
    /// A file a run would write exists already.
    #[error("{0}: exists already (an earlier run's)")]
    Exists(PathBuf),
    /// The directory cannot be created or read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

/// Makes `dir` ready for a run's `files`: creates it if it is missing,
/// refuses a path that is not a directory, and refuses a directory that
/// already holds one of `files` unless `force` (the files are then replaced
/// one by one, atomically, when the run writes them). Temporary files of
/// `files` left by a run that was killed are removed.
pub fn claim_dir(dir: &Path, files: &[&str], force: bool) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: dir.to_owned(),
        source,
    };
    match std::fs::metadata(dir) {
        Ok(meta) if !meta.is_dir() => return Err(OutputError::NotADirectory(dir.to_owned())),
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return std::fs::create_dir_all(dir).map_err(io);
        }
        Err(e) => return Err(io(e)),
    }
    let found: Vec<&str> = files
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect();
    if found.is_empty() || force {
        return remove_stale_temporaries(dir, files).map_err(io);
    }
    Err(OutputError::Occupied {
        dir: dir.to_owned(),
        files: found.join(", "),
    })
}

/// Removes the temporaries [`AtomicFile`] leaves for `files` when its
/// process is killed before the rename.
fn remove_stale_temporaries(dir: &Path, files: &[&str]) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let name = entry?.file_name();
        let name = name.to_string_lossy();
        let stale = files.iter().any(|f| {
            name.strip_prefix('.')
                .and_then(|rest| rest.strip_prefix(f))
                .is_some_and(|rest| rest.starts_with(".tmp-"))
        });
        if stale {
            std::fs::remove_file(dir.join(&*name))?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_earlier_run_is_not_replaced_without_force() {
        let dir = std::env::temp_dir().join(format!("claim-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        claim_dir(&dir, &["rules.lcsr"], false).unwrap();
        assert!(dir.is_dir(), "a missing directory is created");
        write_atomic(&dir.join("rules.lcsr"), b"old").unwrap();
        let error = claim_dir(&dir, &["curve.csv", "rules.lcsr"], false).unwrap_err();
        assert!(error.to_string().contains("rules.lcsr"), "{error}");
        claim_dir(&dir, &["rules.lcsr"], true).unwrap();
        let file = dir.join("rules.lcsr");
        assert!(matches!(
            claim_dir(&file, &[], false),
            Err(OutputError::NotADirectory(_))
        ));
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_in_place() {
        let dir = std::env::temp_dir().join(format!("atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("rules.bin");
        write_atomic(&path, b"old").unwrap();
        {
            let mut file = AtomicFile::create(&path).unwrap();
            file.write_all(b"new, half written").unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1, "the temporary file is removed");
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
    }

    #[test]
    fn a_killed_run_s_temporaries_are_removed_by_the_next_claim() {
        let dir = std::env::temp_dir().join(format!("stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in [
            ".rules.lcsr.tmp-12",
            ".curve.csv.tmp-7",
            ".notes.tmp-3",
            "rules.lcsr.tmp-1",
        ] {
            std::fs::write(dir.join(name), b"half").unwrap();
        }
        claim_dir(&dir, &["rules.lcsr", "curve.csv"], false).unwrap();
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [".notes.tmp-3", "rules.lcsr.tmp-1"],
            "only its own files' temporaries"
        );
    }
}
