//! One file written atomically: under a temporary name beside it, fsynced,
//! renamed into place.

use crate::error::Error;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file being written under a temporary name; [`AtomicFile::commit`] puts it
/// in place, dropping it uncommitted removes it.
///
/// A write that fails (a full disk) is not returned to the writer: from then on
/// the file only counts the bytes and positions it is given, and `commit`
/// returns the first error. Writers that cannot survive an error midway (the
/// MCAP writer panics on a failed chunk) thus always run to their end, and the
/// error still names the file.
pub struct AtomicFile {
    file: Option<BufWriter<File>>,
    temp: PathBuf,
    dest: PathBuf,
    failed: Option<std::io::Error>,
    /// The position and length the writer has been given \[bytes\].
    position: u64,
    length: u64,
}

impl AtomicFile {
    /// Starts writing `dest` (under a temporary name beside it).
    pub fn create(dest: &Path) -> Result<Self, Error> {
        let (temp, file) = create_temp(dest)?;
        Ok(Self {
            file: Some(BufWriter::new(file)),
            temp,
            dest: dest.to_path_buf(),
            failed: None,
            position: 0,
            length: 0,
        })
    }

    /// Flushes and fsyncs the file, then renames it over the destination; the
    /// first write error instead, if there was one.
    pub fn commit(self) -> Result<(), Error> {
        self.commit_with(|_| Ok(()))
    }

    /// [`Self::commit`], once `finish` has edited the whole written file in place.
    pub fn commit_with(
        mut self,
        finish: impl FnOnce(&mut File) -> std::io::Result<()>,
    ) -> Result<(), Error> {
        let file = self.file.take().expect("a file until committed");
        let io = |e| Error::io(&self.dest, e);
        if let Some(e) = self.failed.take() {
            drop(file);
            let _ = std::fs::remove_file(&self.temp);
            return Err(io(e));
        }
        let committed = file
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|mut file| {
                finish(&mut file)?;
                file.sync_all()
            })
            .and_then(|()| std::fs::rename(&self.temp, &self.dest));
        if committed.is_err() {
            let _ = std::fs::remove_file(&self.temp);
        }
        committed.map_err(io)
    }

    /// Records the first error; the writer is told it succeeded.
    fn record(&mut self, result: std::io::Result<()>) {
        if let Err(e) = result {
            self.failed.get_or_insert(e);
        }
    }

    fn writer(&mut self) -> Option<&mut BufWriter<File>> {
        match self.failed {
            None => self.file.as_mut(),
            Some(_) => None,
        }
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
        if let Some(w) = self.writer() {
            let written = w.write_all(buf);
            self.record(written);
        }
        self.position += buf.len() as u64;
        self.length = self.length.max(self.position);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if let Some(w) = self.writer() {
            let flushed = w.flush();
            self.record(flushed);
        }
        Ok(())
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            SeekFrom::Start(n) => Some(n),
            SeekFrom::Current(d) => self.position.checked_add_signed(d),
            SeekFrom::End(d) => self.length.checked_add_signed(d),
        };
        let Some(target) = target else {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "seek before the start of the file",
            ));
        };
        if let Some(w) = self.writer() {
            let sought = w.seek(SeekFrom::Start(target)).map(|_| ());
            self.record(sought);
        }
        self.position = target;
        Ok(target)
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
    let (temp, file) = create_temp(dest)?;
    drop(file);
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

/// The suffix of every temporary file: the next run into a directory removes
/// those a killed run left.
pub const TEMP_SUFFIX: &str = ".monodrive-tmp";

/// A new file `.<name>.<pid>-<random>`[`TEMP_SUFFIX`] beside `dest` (so the
/// rename stays on one file system), created exclusively: never an existing
/// file, never through a symlink planted at that name, and not predictable.
fn create_temp(dest: &Path) -> Result<(PathBuf, File), Error> {
    use std::hash::{BuildHasher, Hasher};
    let name = dest.file_name().ok_or_else(|| Error::Io {
        file: dest.display().to_string(),
        message: "expected a file path".into(),
    })?;
    loop {
        // RandomState is seeded from the OS's randomness, per instance.
        let random = std::collections::hash_map::RandomState::new()
            .build_hasher()
            .finish();
        let temp = dest.with_file_name(format!(
            ".{}.{}-{random:016x}{TEMP_SUFFIX}",
            name.to_string_lossy(),
            std::process::id()
        ));
        match File::options()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(file) => return Ok((temp, file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(Error::io(dest, e)),
        }
    }
}
