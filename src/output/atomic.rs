//! Outputs that are never lost or half-written, even on a full disk, an
//! interrupt or a second run into the same directory:
//!
//! - [`AtomicFile`] writes to a temporary name beside the destination, fsyncs and
//!   renames it into place, so a reader sees the old file or the complete new one.
//!   Renaming replaces a symlink at the destination instead of writing through it.
//! - [`OutputLock`] holds an output directory for one run at a time.
//! - [`Staging`] collects a run's files beside the output directory and moves them
//!   into place together once the run has written them all: a run that fails (a
//!   full disk, an error) leaves the previous run's report and logs as they were.
//! - [`Manifest`] lists the files a run wrote, so that the next run removes only
//!   those of them it did not write again, never a file it did not write.

use crate::error::Error;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file being written under a temporary name; [`AtomicFile::commit`] puts it
/// in place, dropping it uncommitted removes it.
pub struct AtomicFile {
    file: Option<BufWriter<File>>,
    temp: PathBuf,
    dest: PathBuf,
}

impl AtomicFile {
    /// Starts writing `dest` (under its [`temp_path`]).
    pub fn create(dest: &Path) -> Result<Self, Error> {
        let temp = temp_path(dest)?;
        let file = File::create(&temp).map_err(|e| Error::io(&temp, e))?;
        Ok(Self {
            file: Some(BufWriter::new(file)),
            temp,
            dest: dest.to_path_buf(),
        })
    }

    /// Flushes and fsyncs the file, then renames it over the destination.
    pub fn commit(mut self) -> Result<(), Error> {
        let file = self.file.take().expect("a file until committed");
        let file = file
            .into_inner()
            .map_err(|e| Error::io(&self.dest, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(&self.dest, e))?;
        std::fs::rename(&self.temp, &self.dest).map_err(|e| Error::io(&self.dest, e))
    }

    fn writer(&mut self) -> &mut BufWriter<File> {
        self.file.as_mut().expect("a file until committed")
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.writer().seek(pos)
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes).map_err(|e| Error::io(path, e))?;
    file.commit()
}

/// Writes `dest` atomically with `write`, a writer that can only be given a
/// path (such as plotters' SVG backend): it writes a temporary path beside
/// `dest`, which is then fsynced and renamed into place, or removed on error.
pub fn write_through(
    dest: &Path,
    write: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<(), Error> {
    let temp = temp_path(dest)?;
    let written = write(&temp).and_then(|()| {
        let file = File::open(&temp).map_err(|e| Error::io(dest, e))?;
        file.sync_all().map_err(|e| Error::io(dest, e))?;
        std::fs::rename(&temp, dest).map_err(|e| Error::io(dest, e))
    });
    if written.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    written
}

/// Where `dest` is written before it is renamed into place: `.<name>.<pid>.tmp`
/// in the same directory (so the rename stays on one file system).
fn temp_path(dest: &Path) -> Result<PathBuf, Error> {
    let name = dest.file_name().ok_or_else(|| Error::Io {
        file: dest.display().to_string(),
        message: "expected a file path".into(),
    })?;
    Ok(dest.with_file_name(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// The name of the lock file in a held output directory.
pub const LOCK_FILE: &str = ".monodrive.lock";

/// An output directory held by this process until dropped: a lock file made
/// with `O_EXCL`, holding the holder's PID. A lock whose holder has exited
/// (its PID is not running) is stale and taken over.
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// Creates `dir` if needed and locks it; an error naming the holder if
    /// another running process holds it.
    pub fn acquire(dir: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        for _ in 0..2 {
            match File::options().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    writeln!(file, "{}", std::process::id()).map_err(|e| Error::io(&path, e))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let holder = holder.trim();
                    if holder.parse::<u32>().is_ok_and(is_running) {
                        return Err(Error::Io {
                            file: dir.display().to_string(),
                            message: format!(
                                "in use by another monodrive run (PID {holder}, lock file {LOCK_FILE}); wait for it or choose another --out"
                            ),
                        });
                    }
                    // Stale: its holder has exited.
                    std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
                }
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
        Err(Error::Io {
            file: path.display().to_string(),
            message: "could not take the lock".into(),
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` exists (Linux and other systems with `/proc`; elsewhere
/// every lock counts as held).
fn is_running(pid: u32) -> bool {
    if !Path::new("/proc/self").exists() {
        return true;
    }
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The name of the staging directory inside an output directory.
pub const STAGING_DIR: &str = ".monodrive-staging";

/// A run's outputs, written under `out/.monodrive-staging` and moved into `out`
/// by [`Staging::publish`]; dropped unpublished (an error), they are removed.
/// Start it with `out` locked ([`OutputLock`]): a staging directory found then is
/// a killed run's, and is cleared.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    published: bool,
}

impl Staging {
    /// An empty staging directory for `out`.
    pub fn start(out: &Path) -> Result<Self, Error> {
        let dir = out.join(STAGING_DIR);
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(Self {
            out: out.to_path_buf(),
            dir,
            published: false,
        })
    }

    /// Where the run writes what will be `out`'s files.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Moves every file of `manifest` from staging into `out` (renames, each
    /// atomic), then makes it `out`'s manifest ([`Manifest::replace`]).
    pub fn publish(mut self, manifest: &Manifest, complete: bool) -> Result<(), Error> {
        for file in &manifest.files {
            let (from, to) = (self.dir.join(file), self.out.join(file));
            if !from.exists() {
                continue;
            }
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
            }
            std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
        manifest.replace(&self.out, complete)?;
        self.published = true;
        std::fs::remove_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.published {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// The name of the manifest in an output directory.
pub const MANIFEST_FILE: &str = ".monodrive-manifest";

/// The files (relative to the output directory) one run wrote there.
#[derive(Debug, Default)]
pub struct Manifest {
    files: Vec<PathBuf>,
}

impl Manifest {
    /// Records `path` (relative to the output directory) as written.
    pub fn add(&mut self, path: impl Into<PathBuf>) {
        self.files.push(path.into());
    }

    /// Makes this the manifest of `dir`. With `complete`, the files the previous
    /// run's manifest lists that this run did not write are removed; without, they
    /// stay and stay listed, for the next complete run to remove.
    pub fn replace(&self, dir: &Path, complete: bool) -> Result<(), Error> {
        let path = dir.join(MANIFEST_FILE);
        let previous = std::fs::read_to_string(&path).unwrap_or_default();
        let mut files = self.files.clone();
        for old in previous.lines().map(Path::new) {
            let inside = old
                .components()
                .all(|c| matches!(c, std::path::Component::Normal(_)));
            if !inside || files.iter().any(|f| f == old) {
                continue;
            }
            if complete {
                let _ = std::fs::remove_file(dir.join(old));
            } else {
                files.push(old.to_path_buf());
            }
        }
        let mut text = String::new();
        for f in &files {
            text.push_str(&f.to_string_lossy());
            text.push('\n');
        }
        write_atomically(&path, text.as_bytes())
    }
}
