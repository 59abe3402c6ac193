//! One run at a time in an output directory: an OS lock (`flock`) on
//! [`LOCK_FILE`]. The kernel releases it when its holder exits, however it
//! exits (`kill -9` included), so a lock is never stale and never needs taking
//! over; a PID written in the file is only for the refusal's message.

use crate::error::Error;
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

/// The name of the lock file in an output directory. It stays after the run
/// (removing it would let two runs lock two different files); it holds the
/// last holder's PID.
pub const LOCK_FILE: &str = ".monodrive.lock";

/// An output directory held by this process until dropped.
pub struct OutputLock {
    _file: File,
}

impl OutputLock {
    /// Creates `dir` if needed and locks it; an error naming the holder if
    /// another process holds it, or if the lock file is a symlink.
    pub fn acquire(dir: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .mode(0o644)
            .custom_flags(libc::O_NOFOLLOW)
            .open(&path)
            .map_err(|e| match e.raw_os_error() {
                Some(libc::ELOOP) => Error::Io {
                    file: path.display().to_string(),
                    message: "is a symlink: expected monodrive's own lock file".into(),
                },
                _ => Error::io(&path, e),
            })?;
        // SAFETY: flock on a descriptor this function owns; no memory is shared.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            let e = std::io::Error::last_os_error();
            if e.raw_os_error() != Some(libc::EWOULDBLOCK) {
                return Err(Error::io(&path, e));
            }
            let mut holder = String::new();
            let _ = (&file).take(64).read_to_string(&mut holder);
            let holder = match holder.trim() {
                "" => "PID not yet written".to_string(),
                pid => format!("PID {pid}"),
            };
            return Err(Error::Io {
                file: dir.display().to_string(),
                message: format!(
                    "in use by another monodrive run ({holder}, lock file {LOCK_FILE}); wait for it or choose another --out"
                ),
            });
        }
        file.set_len(0).map_err(|e| Error::io(&path, e))?;
        file.rewind().map_err(|e| Error::io(&path, e))?;
        writeln!(file, "{}", std::process::id()).map_err(|e| Error::io(&path, e))?;
        Ok(Self { _file: file })
    }
}
