//! Outputs that are never half written, never a mix of two runs, and never
//! written over anything but a regular file a run owns.
//!
//! - **A file** ([`AtomicFile`]) is written to a temporary file in its
//!   directory, synced, and renamed over the old one: at every instant the
//!   path holds the complete old file or the complete new one.
//! - **A set of files** ([`OutputSet`], the `--out` directory of `train`,
//!   `compare`, `mux` and `maze`) is written into a fresh sibling directory,
//!   `.NAME.new-PID`, that is then swapped with `--out` in one
//!   `renameat2(RENAME_EXCHANGE)`: `--out` holds the whole old set or the
//!   whole new one. The entries of `--out` that are not the run's files (a
//!   replay page, a trace, `compare`'s subdirectory) are then moved from the
//!   replaced directory into the new one, and the replaced one is removed.
//!   A run killed midway leaves its sibling; the next claim of `--out`
//!   finishes that work (an unfinished set, marked by [`STAGING_MARK`], is
//!   removed, a replaced directory emptied back into `--out`).
//! - **A lock**: [`OutputSet::claim`] takes an advisory `flock` on the
//!   `--out` directory and holds it until the set is in place, so a second
//!   run on the same `--out` is refused at once ([`OutputError::InUse`]).
//!   The claim also refuses an earlier run's results unless forced, refuses
//!   a path among the run's files that is not a regular file, and probes
//!   that `--out` can be written and swapped before the run starts.
//! - **A single file** ([`OutputFile`], `--trace` and `replay --out`) is an
//!   [`AtomicFile`] over a missing path or a regular file; a character
//!   device or a FIFO is written straight into, `-` is standard output, and
//!   a symbolic link or any other kind of file is refused.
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

/// The layout version of every `--json` object, its `schema` key
/// (docs/json.md has each command's keys). Raised when a key goes or
/// changes its meaning; a new key leaves it as it is.
pub const JSON_SCHEMA: u32 = 1;

use nix::fcntl::{renameat2, RenameFlags};
use std::fs::{File, FileType};
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt};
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
    /// temporary file is removed and the old file stays. Once renamed, the
    /// file is in place: a directory that cannot be synced after it is a
    /// warning, not a failure.
    pub fn commit(mut self) -> io::Result<Option<OutputWarning>> {
        let Some(file) = self.file.take() else {
            return Ok(None);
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
        let synced = sync_dir(parent_of(&self.path));
        Ok(synced.err().map(|source| OutputWarning::NotDurable {
            path: self.path.clone(),
            source,
        }))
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

/// Why an output cannot be written where it was asked for.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path exists and is not a directory.
    #[error("{0}: not a directory")]
    NotADirectory(PathBuf),
    /// The path is a symbolic link whose target does not exist.
    #[error("{path}: a symbolic link to nothing ({} does not exist)", target.display())]
    DanglingLink {
        /// The link.
        path: PathBuf,
        /// What it points to.
        target: PathBuf,
    },
    /// The path is a kind of file a run does not write over.
    #[error(
        "{path}: not a regular file but a {kind}; a run replaces only regular files \
         (and writes straight into character devices and FIFOs)"
    )]
    NotRegular {
        /// The path.
        path: PathBuf,
        /// What it is, such as `symbolic link`.
        kind: &'static str,
    },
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
    /// Another run holds the directory's lock.
    #[error("{0}: in use by another run")]
    InUse(PathBuf),
    /// The directory cannot be swapped by a rename: it is a mount point.
    #[error("{0}: a mount point, which the output set cannot be swapped into")]
    MountPoint(PathBuf),
    /// The directory is, or holds, the working directory, which a swap
    /// would leave behind.
    #[error("{0}: holds the working directory, which the output set cannot be swapped into")]
    HoldsWorkingDir(PathBuf),
    /// The directory's file system cannot exchange two names atomically.
    #[error("{path}: its file system cannot swap the output set in atomically: {source}")]
    NoExchange {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The path cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

/// What went wrong after an output was in place: said, not failed.
#[derive(Debug, thiserror::Error)]
pub enum OutputWarning {
    /// The rename that put the output in place may not survive a crash.
    #[error("{path} is in place, but its rename may not be durable: syncing its directory failed: {source}")]
    NotDurable {
        /// The output.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A directory a set replaced, or a killed run's unfinished one, could
    /// not be emptied into `--out`.
    #[error("{left}: what a run left there could not be moved into {dir} ({source}); the next run on {dir} tries again")]
    Left {
        /// The replaced directory.
        left: PathBuf,
        /// The output directory.
        dir: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

/// [`OutputError::Write`] of `path`, for `map_err`.
pub fn write_error(path: &Path) -> impl FnOnce(io::Error) -> OutputError {
    let path = path.to_owned();
    move |source| OutputError::Write { path, source }
}

/// The file in an unfinished set's directory that tells it from a
/// directory a set replaced, which holds no such file.
pub const STAGING_MARK: &str = ".host-sim-staging";

/// The file [`OutputSet::claim`] creates in `--out` to probe it.
const PROBE: &str = ".host-sim-probe";

/// An output directory claimed for one run: locked, its earlier results
/// checked, and a fresh sibling directory ready for the run's files, which
/// [`OutputSet::commit`] swaps in. Dropped uncommitted, the sibling is
/// removed and `--out` is as it was.
pub struct OutputSet {
    /// `--out` as given, for messages.
    dir: PathBuf,
    /// `--out` with links resolved: the name the swap renames.
    real: PathBuf,
    /// The sibling the run writes into.
    staging: PathBuf,
    files: Vec<String>,
    /// Names an earlier set of this kind may hold that this one does not
    /// write: their old copies go with the replaced set.
    replaces: Vec<String>,
    /// What the claim could not finish of killed runs' leftovers, told
    /// with the commit's own warnings.
    warnings: Vec<OutputWarning>,
    /// Holds the `flock` on `real` until the set is in place.
    _lock: File,
}

/// A set swapped into place.
pub struct Committed {
    /// The set's files in `--out`.
    pub files: Vec<PathBuf>,
    /// What went wrong after the swap.
    pub warnings: Vec<OutputWarning>,
}

impl OutputSet {
    /// Claims `dir` for a run's `files`: creates it if it is missing,
    /// refuses a path that is not a directory, a directory another run
    /// holds, a directory that already holds one of `files` unless `force`,
    /// and one of `files` that is not a regular file; finishes what a killed
    /// run left; and probes that `dir` can be written and swapped.
    pub fn claim(dir: &Path, files: &[&str], force: bool) -> Result<Self, OutputError> {
        ensure_dir(dir)?;
        let real = dir.canonicalize().map_err(write_error(dir))?;
        let parent = real
            .parent()
            .ok_or_else(|| OutputError::MountPoint(dir.to_owned()))?;
        let device = |path: &Path| std::fs::metadata(path).map(|m| m.dev());
        if device(&real).map_err(write_error(dir))? != device(parent).map_err(write_error(dir))? {
            return Err(OutputError::MountPoint(dir.to_owned()));
        }
        if std::env::current_dir().is_ok_and(|cwd| cwd.starts_with(&real)) {
            return Err(OutputError::HoldsWorkingDir(dir.to_owned()));
        }
        let lock = lock(&real, dir)?;
        let prefix = format!(
            ".{}.new-",
            real.file_name().unwrap_or_default().to_string_lossy()
        );
        let warnings = finish_killed_runs(parent, &prefix, &real, dir).map_err(write_error(dir))?;
        remove_stale_temporaries(&real, files).map_err(write_error(dir))?;
        let mut found = Vec::new();
        for &name in files {
            let path = real.join(name);
            match std::fs::symlink_metadata(&path) {
                Ok(meta) if meta.is_file() => found.push(name),
                Ok(meta) => {
                    return Err(OutputError::NotRegular {
                        path: dir.join(name),
                        kind: kind_name(meta.file_type()),
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(write_error(&path)(e)),
            }
        }
        if !found.is_empty() && !force {
            return Err(OutputError::Occupied {
                dir: dir.to_owned(),
                files: found.join(", "),
            });
        }
        let staging = parent.join(format!("{prefix}{}", std::process::id()));
        let set = Self {
            dir: dir.to_owned(),
            staging,
            files: files.iter().map(|f| f.to_string()).collect(),
            replaces: Vec::new(),
            warnings,
            _lock: lock,
            real,
        };
        set.prepare_staging()?;
        Ok(set)
    }

    /// Probes `--out` with a file created in it, creates the sibling the
    /// run writes into (with `--out`'s permissions and owner), and exchanges the probe
    /// with the sibling's mark and back, as the commit will exchange the two.
    fn prepare_staging(&self) -> Result<(), OutputError> {
        let probe = self.real.join(PROBE);
        File::create(&probe).map_err(write_error(&self.dir))?;
        let prepared = self.make_staging(&probe);
        let _ = std::fs::remove_file(&probe);
        prepared
    }

    /// [`OutputSet::prepare_staging`] once the probe is in `--out`.
    fn make_staging(&self, probe: &Path) -> Result<(), OutputError> {
        let staging = &self.staging;
        std::fs::create_dir(staging).map_err(write_error(parent_of(staging)))?;
        let mark = staging.join(STAGING_MARK);
        File::create(&mark).map_err(write_error(staging))?;
        let meta = std::fs::metadata(&self.real).map_err(write_error(&self.dir))?;
        std::fs::set_permissions(staging, meta.permissions()).map_err(write_error(staging))?;
        // Root gives the new --out to the old one's owner; a run that is not
        // root cannot, and the new --out is then its own.
        let _ = std::os::unix::fs::chown(staging, Some(meta.uid()), Some(meta.gid()));
        exchange(probe, &mark)
            .and_then(|()| exchange(probe, &mark))
            .map_err(|source| OutputError::NoExchange {
                path: self.dir.clone(),
                source,
            })
    }

    /// The directory the run writes its files into before the commit.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Whether `path` names one of the set's files in `--out`.
    pub fn holds(&self, path: &Path) -> bool {
        let (Some(parent), Some(name)) = (path.parent(), path.file_name()) else {
            return false;
        };
        let parent = if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            parent
        };
        parent.canonicalize().is_ok_and(|p| p == self.real)
            && self.files.iter().any(|f| name == f.as_str())
    }

    /// This set, replacing in `--out` also the entries `names` that an
    /// earlier set of this kind may hold and this one does not write (the
    /// optional files of a run: `train --checkpoints`'s): they are not
    /// kept, so `--out` never mixes two runs' files.
    pub fn replacing(mut self, names: &[&str]) -> Self {
        self.replaces = names
            .iter()
            .filter(|n| !self.files.iter().any(|f| f == *n))
            .map(|n| n.to_string())
            .collect();
        self
    }

    /// Swaps the set into `--out` in one rename, then moves the replaced
    /// directory's other entries into the new `--out` and removes it. Fails
    /// (the old set staying) if one of the files was not written.
    pub fn commit(mut self) -> Result<Committed, OutputError> {
        for name in &self.files {
            let path = self.staging.join(name);
            if let Err(source) = std::fs::symlink_metadata(&path) {
                return Err(OutputError::Write { path, source });
            }
        }
        sync_dir(&self.staging).map_err(write_error(&self.staging))?;
        exchange(&self.staging, &self.real).map_err(write_error(&self.dir))?;
        // The new set is in place: from here what fails is said, not failed.
        // A mark left in --out is removed by the next claim.
        let _ = std::fs::remove_file(self.real.join(STAGING_MARK));
        let mut warnings = std::mem::take(&mut self.warnings);
        if let Err(source) = sync_dir(parent_of(&self.real)) {
            let path = self.dir.clone();
            warnings.push(OutputWarning::NotDurable { path, source });
        }
        if let Err(source) = retire(&self.staging, &self.real, &self.replaces) {
            warnings.push(OutputWarning::Left {
                left: self.staging.clone(),
                dir: self.dir.clone(),
                source,
            });
        }
        Ok(Committed {
            files: self.files.iter().map(|f| self.dir.join(f)).collect(),
            warnings,
        })
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // Only an unfinished set carries the mark; a replaced directory
        // that could not be emptied is the next claim's to finish.
        if self.staging.join(STAGING_MARK).exists() {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Makes sure `dir` is a directory: creates it if missing, refuses another
/// kind of file and a symbolic link to nothing.
fn ensure_dir(dir: &Path) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            std::fs::create_dir_all(dir).map_err(write_error(dir))
        }
        Err(e) => Err(write_error(dir)(e)),
        Ok(_) => match std::fs::metadata(dir) {
            Ok(meta) if meta.is_dir() => Ok(()),
            Ok(_) => Err(OutputError::NotADirectory(dir.to_owned())),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Err(OutputError::DanglingLink {
                path: dir.to_owned(),
                target: std::fs::read_link(dir).unwrap_or_default(),
            }),
            Err(e) => Err(write_error(dir)(e)),
        },
    }
}

/// Takes the `flock` on the directory `real`, refusing at once if another
/// run holds it.
fn lock(real: &Path, dir: &Path) -> Result<File, OutputError> {
    loop {
        let file = File::open(real).map_err(write_error(dir))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(OutputError::InUse(dir.to_owned()))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(write_error(dir)(e)),
        }
        // A run that swapped its set in meanwhile released the directory it
        // replaced, not the one now at the path: lock that one instead.
        let locked = file.metadata().map_err(write_error(dir))?;
        let now = std::fs::metadata(real).map_err(write_error(dir))?;
        if (locked.dev(), locked.ino()) == (now.dev(), now.ino()) {
            return Ok(file);
        }
    }
}

/// Finishes what runs no longer running left: a mark or a probe in `real`
/// is removed, and of its siblings `prefix`PID, unfinished sets are removed
/// and replaced directories emptied into `real`; one that cannot be is
/// left as it is, with a warning. Its own process id is a dead run's too:
/// it has no sibling yet.
fn finish_killed_runs(
    parent: &Path,
    prefix: &str,
    real: &Path,
    dir: &Path,
) -> io::Result<Vec<OutputWarning>> {
    for left in [STAGING_MARK, PROBE] {
        let _ = std::fs::remove_file(real.join(left));
    }
    let own = std::process::id().to_string();
    let mut warnings = Vec::new();
    for entry in std::fs::read_dir(parent)? {
        let name = entry?.file_name();
        let killed = name
            .to_string_lossy()
            .strip_prefix(prefix)
            .is_some_and(|pid| pid == own || gone(pid));
        if !killed {
            continue;
        }
        let left = parent.join(name);
        if let Err(source) = retire(&left, real, &[]) {
            let dir = dir.to_owned();
            warnings.push(OutputWarning::Left { left, dir, source });
        }
    }
    Ok(warnings)
}

/// Empties `old` and removes it. Holding [`STAGING_MARK`] it is an
/// unfinished set: everything in it goes. Otherwise it is a directory a
/// set replaced: an entry `into` has too is superseded and goes, and so
/// does one of the names the new set `replaces`; any other (not the set's)
/// is moved into `into`, never over anything.
fn retire(old: &Path, into: &Path, replaces: &[String]) -> io::Result<()> {
    let unfinished = old.join(STAGING_MARK).exists();
    for entry in std::fs::read_dir(old)? {
        let name = entry?.file_name();
        let (from, to) = (old.join(&name), into.join(&name));
        let replaced = replaces.iter().any(|r| name == r.as_str());
        if unfinished || replaced || to.symlink_metadata().is_ok() {
            std::fs::remove_file(&from)?;
        } else {
            renameat2(None, &from, None, &to, RenameFlags::RENAME_NOREPLACE)?;
        }
    }
    std::fs::remove_dir(old)
}

/// Exchanges the names `a` and `b` in one step.
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    Ok(renameat2(None, a, None, b, RenameFlags::RENAME_EXCHANGE)?)
}

/// Syncs the directory `dir`, so that renames in it last.
fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// The directory `path` is in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Whether the process `pid` (as in a temporary's name) no longer runs.
fn gone(pid: &str) -> bool {
    pid.parse::<u32>()
        .is_ok_and(|pid| !Path::new("/proc").join(pid.to_string()).exists())
}

/// Removes the temporaries [`AtomicFile`] left for `files` in `dir` when its
/// process was killed before the rename: those of processes no longer
/// running.
fn remove_stale_temporaries(dir: &Path, files: &[&str]) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let name = entry?.file_name();
        let name = name.to_string_lossy();
        let stale = files.iter().any(|f| {
            name.strip_prefix('.')
                .and_then(|rest| rest.strip_prefix(f))
                .and_then(|rest| rest.strip_prefix(".tmp-"))
                .is_some_and(gone)
        });
        if stale {
            std::fs::remove_file(dir.join(&*name))?;
        }
    }
    Ok(())
}

/// What a kind of file is called in messages.
fn kind_name(kind: FileType) -> &'static str {
    match () {
        _ if kind.is_symlink() => "symbolic link",
        _ if kind.is_dir() => "directory",
        _ if kind.is_block_device() => "block device",
        _ if kind.is_char_device() => "character device",
        _ if kind.is_fifo() => "FIFO",
        _ if kind.is_socket() => "socket",
        _ => "regular file",
    }
}

/// The path that names standard output.
pub const STDOUT: &str = "-";

/// One output file outside a set (`--trace`, `replay --out`): how it is
/// written depends on what the path is.
pub enum OutputFile {
    /// A missing path or a regular file: written beside it and renamed over it.
    Replaced(AtomicFile),
    /// A character device or a FIFO: written straight into, since a rename
    /// would replace the device or FIFO itself.
    Through(BufWriter<File>),
    /// [`STDOUT`].
    Stdout(BufWriter<io::Stdout>),
}

impl OutputFile {
    /// Opens `path` for writing: [`STDOUT`], a character device or a FIFO
    /// as they are; a missing path (its directory created, and temporaries
    /// of killed runs for it removed) or, with `force`, a regular file as
    /// an [`AtomicFile`]. Refuses a regular file without `force`, and
    /// symbolic links and other kinds of file.
    pub fn create(path: &Path, force: bool) -> Result<Self, OutputError> {
        if path == Path::new(STDOUT) {
            return Ok(Self::Stdout(BufWriter::new(io::stdout())));
        }
        match std::fs::symlink_metadata(path) {
            Ok(meta) if meta.file_type().is_char_device() || meta.file_type().is_fifo() => {
                let file = File::options().write(true).open(path);
                Ok(Self::Through(BufWriter::new(
                    file.map_err(write_error(path))?,
                )))
            }
            Ok(meta) if meta.is_file() && !force => Err(OutputError::Exists(path.to_owned())),
            Ok(meta) if !meta.is_file() => Err(OutputError::NotRegular {
                path: path.to_owned(),
                kind: kind_name(meta.file_type()),
            }),
            Err(e) if e.kind() != io::ErrorKind::NotFound => Err(write_error(path)(e)),
            _ => {
                let dir = parent_of(path);
                let name = path.file_name().unwrap_or_default().to_string_lossy();
                std::fs::create_dir_all(dir)
                    .and_then(|()| remove_stale_temporaries(dir, &[&name]))
                    .and_then(|()| AtomicFile::create(path))
                    .map(Self::Replaced)
                    .map_err(write_error(path))
            }
        }
    }

    /// Finishes the file: commits an [`AtomicFile`], flushes the others.
    pub fn finish(self) -> io::Result<Option<OutputWarning>> {
        match self {
            Self::Replaced(file) => file.commit(),
            Self::Through(mut file) => file.flush().map(|()| None),
            Self::Stdout(mut out) => out.flush().map(|()| None),
        }
    }
}

impl Write for OutputFile {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        match self {
            Self::Replaced(file) => file.write(bytes),
            Self::Through(file) => file.write(bytes),
            Self::Stdout(out) => out.write(bytes),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::Replaced(file) => file.flush(),
            Self::Through(file) => file.flush(),
            Self::Stdout(out) => out.flush(),
        }
    }
}

/// Writes `bytes` to `path` atomically; a directory that cannot be synced
/// after the rename is an error here, as it is for the files of a set,
/// which are not in place before their set is swapped in.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)?;
    match file.commit()? {
        None => Ok(()),
        Some(warning) => Err(io::Error::other(warning.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An empty directory of this test, named after `name`.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// Claims `dir` for `files`, writes each as `text` and commits.
    fn write_set(dir: &Path, files: &[&str], text: &str, force: bool) -> Committed {
        let set = OutputSet::claim(dir, files, force).unwrap();
        for name in files {
            write_atomic(&set.staging().join(name), text.as_bytes()).unwrap();
        }
        set.commit().unwrap()
    }

    #[test]
    fn an_earlier_run_is_not_replaced_without_force() {
        let dir = scratch("claim").join("out");
        let committed = write_set(&dir, &["rules.lcsr"], "old", false);
        assert_eq!(committed.files, [dir.join("rules.lcsr")]);
        assert!(committed.warnings.is_empty());
        let error = OutputSet::claim(&dir, &["curve.csv", "rules.lcsr"], false).err();
        assert!(
            matches!(error, Some(OutputError::Occupied { .. })),
            "{error:?}"
        );
        write_set(&dir, &["rules.lcsr"], "new", true);
        assert_eq!(std::fs::read(dir.join("rules.lcsr")).unwrap(), b"new");
        assert!(matches!(
            OutputSet::claim(&dir.join("rules.lcsr"), &[], false),
            Err(OutputError::NotADirectory(_))
        ));
    }

    #[test]
    fn a_set_is_swapped_in_whole_and_other_entries_stay() {
        let root = scratch("swap");
        let dir = root.join("out");
        let files = ["a.csv", "b.txt"];
        write_set(&dir, &files, "old", false);
        std::fs::write(dir.join("page.html"), "mine").unwrap();
        std::fs::create_dir(dir.join("compare")).unwrap();
        let set = OutputSet::claim(&dir, &files, true).unwrap();
        assert!(set.holds(&dir.join("b.txt")) && !set.holds(&dir.join("page.html")));
        write_atomic(&set.staging().join("a.csv"), b"new").unwrap();
        assert!(set.commit().is_err(), "b.txt was not written: no swap");
        assert_eq!(std::fs::read(dir.join("a.csv")).unwrap(), b"old");
        assert_eq!(names(&root), ["out"], "the unfinished set is removed");
        write_set(&dir, &files, "new", true);
        assert_eq!(names(&dir), ["a.csv", "b.txt", "compare", "page.html"]);
        assert_eq!(std::fs::read(dir.join("b.txt")).unwrap(), b"new");
        assert_eq!(std::fs::read(dir.join("page.html")).unwrap(), b"mine");
        assert_eq!(names(&root), ["out"]);
    }

    #[test]
    fn a_set_replacing_optional_files_drops_an_earlier_run_s_copies() {
        let dir = scratch("replacing").join("out");
        write_set(&dir, &["rules.lcsr", "rules-1.lcsr"], "old", false);
        std::fs::write(dir.join("page.html"), "mine").unwrap();
        // A run without the optional file: the earlier copy goes, and what
        // is not of this kind of set stays.
        let set = OutputSet::claim(&dir, &["rules.lcsr"], true)
            .unwrap()
            .replacing(&["rules-1.lcsr", "rules.lcsr"]);
        write_atomic(&set.staging().join("rules.lcsr"), b"new").unwrap();
        set.commit().unwrap();
        assert_eq!(names(&dir), ["page.html", "rules.lcsr"]);
        assert_eq!(std::fs::read(dir.join("rules.lcsr")).unwrap(), b"new");
    }

    #[test]
    fn a_second_claim_is_refused_while_the_first_holds_the_lock() {
        let dir = scratch("lock").join("out");
        let first = OutputSet::claim(&dir, &["a"], false).unwrap();
        let second = OutputSet::claim(&dir, &["a"], false).err();
        assert!(matches!(second, Some(OutputError::InUse(_))), "{second:?}");
        drop(first);
        OutputSet::claim(&dir, &["a"], false).unwrap();
    }

    #[test]
    fn a_killed_run_s_sibling_is_finished_by_the_next_claim() {
        let root = scratch("killed-set");
        let dir = root.join("out");
        write_set(&dir, &["a"], "old", false);
        // No process has these ids: an unfinished set, a replaced directory.
        let unfinished = root.join(".out.new-4194305");
        std::fs::create_dir(&unfinished).unwrap();
        std::fs::write(unfinished.join(STAGING_MARK), "").unwrap();
        std::fs::write(unfinished.join("a"), "half").unwrap();
        let replaced = root.join(".out.new-4194306");
        std::fs::create_dir(&replaced).unwrap();
        std::fs::write(replaced.join("a"), "older").unwrap();
        std::fs::write(replaced.join("page.html"), "mine").unwrap();
        let set = OutputSet::claim(&dir, &["a"], true).unwrap();
        assert_eq!(names(&dir), ["a", "page.html"]);
        assert_eq!(std::fs::read(dir.join("a")).unwrap(), b"old");
        drop(set);
        assert_eq!(names(&root), ["out"]);
        // A directory in both places: left, with a warning, never a refusal.
        std::fs::create_dir_all(dir.join("pages")).unwrap();
        std::fs::create_dir_all(replaced.join("pages")).unwrap();
        let set = OutputSet::claim(&dir, &["a"], true).unwrap();
        write_atomic(&set.staging().join("a"), b"new").unwrap();
        let committed = set.commit().unwrap();
        assert!(
            matches!(&committed.warnings[..], [OutputWarning::Left { left, .. }] if *left == replaced),
            "{:?}",
            committed.warnings
        );
        assert_eq!(names(&root), [".out.new-4194306", "out"]);
    }

    #[test]
    fn a_dangling_link_or_a_link_among_the_files_is_refused() {
        let root = scratch("links");
        let link = root.join("out");
        std::os::unix::fs::symlink(root.join("nowhere"), &link).unwrap();
        let error = OutputSet::claim(&link, &["a"], true).err();
        assert!(
            matches!(error, Some(OutputError::DanglingLink { .. })),
            "{error:?}"
        );
        std::fs::remove_file(&link).unwrap();
        std::fs::create_dir(&link).unwrap();
        std::os::unix::fs::symlink("/proc/self/fd/1", link.join("a")).unwrap();
        let error = OutputSet::claim(&link, &["a"], true).err();
        assert!(
            matches!(
                error,
                Some(OutputError::NotRegular {
                    kind: "symbolic link",
                    ..
                })
            ),
            "{error:?}"
        );
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_in_place() {
        let dir = scratch("atomic");
        let path = dir.join("rules.bin");
        write_atomic(&path, b"old").unwrap();
        {
            let mut file = AtomicFile::create(&path).unwrap();
            file.write_all(b"new, half written").unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(names(&dir).len(), 1, "the temporary file is removed");
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
    }

    #[test]
    fn a_single_file_is_replaced_only_when_regular() {
        let dir = scratch("single");
        let path = dir.join("t.csv");
        let mut file = OutputFile::create(&path, false).unwrap();
        assert!(matches!(file, OutputFile::Replaced(_)));
        file.write_all(b"x").unwrap();
        assert!(file.finish().unwrap().is_none());
        let again = OutputFile::create(&path, false).err();
        assert!(matches!(again, Some(OutputError::Exists(_))), "{again:?}");
        assert!(OutputFile::create(&path, true).is_ok());
        let link = dir.join("link");
        std::os::unix::fs::symlink(&path, &link).unwrap();
        let error = OutputFile::create(&link, true).err();
        assert!(
            matches!(error, Some(OutputError::NotRegular { .. })),
            "{error:?}"
        );
        assert!(matches!(
            OutputFile::create(Path::new(STDOUT), false),
            Ok(OutputFile::Stdout(_))
        ));
    }

    #[test]
    fn temporaries_of_killed_runs_are_removed_and_a_live_one_s_kept() {
        let dir = scratch("stale");
        let live = format!(".rules.lcsr.tmp-{}", std::process::id());
        for name in [
            ".rules.lcsr.tmp-4194305",
            ".curve.csv.tmp-4194306",
            live.as_str(),
            ".notes.tmp-4194307",
            "rules.lcsr.tmp-4194308",
        ] {
            std::fs::write(dir.join(name), b"half").unwrap();
        }
        remove_stale_temporaries(&dir, &["rules.lcsr", "curve.csv"]).unwrap();
        let mut kept = vec![
            ".notes.tmp-4194307".to_string(),
            live,
            "rules.lcsr.tmp-4194308".into(),
        ];
        kept.sort();
        assert_eq!(
            names(&dir),
            kept,
            "only its own files' temporaries of dead runs"
        );
    }
}
