//! Outputs that are never lost or half-written, even on a full disk, an
//! interrupt, a `kill -9` or a second run into the same directory, and that
//! never write or delete through a symlink:
//!
//! - [`AtomicFile`] writes to an unpredictable temporary name created
//!   exclusively beside the destination, fsyncs and renames it into place, so a
//!   reader sees the old file or the complete new one.
//! - [`OutputLock`] holds an output directory for one run at a time (an OS lock,
//!   released by the kernel when its holder exits, however it exits).
//! - [`Staging`] collects a run's files beside the output directory and
//!   publishes them together through a journal: a run that fails leaves the
//!   previous run's files as they were, and one killed while publishing is
//!   completed by the next.
//! - [`Manifest`] lists the files a run wrote with each file's identity, so the
//!   next run removes only files it can prove a run wrote.

mod atomic;
mod lock;
mod publish;

pub use atomic::{write_atomically, write_through, AtomicFile, TEMP_SUFFIX};
pub use lock::{OutputLock, LOCK_FILE};
pub use publish::{Manifest, Staging, MANIFEST_FILE, PUBLISHING_DIR, STAGING_DIR};
