//! A run's outputs published together, through a journal, and the manifest
//! that lets the next run remove exactly what runs wrote.
//!
//! A run writes under `out/`[`STAGING_DIR`]. To publish, it writes there the
//! new manifest and the list of old files to remove, then renames the staging
//! directory to [`PUBLISHING_DIR`]: that rename is the commit. The files are
//! then renamed into `out`, the old ones removed and the new manifest renamed
//! over the old. A run killed before the commit leaves `out` as it was (its
//! staging is cleared by the next run); one killed after it is rolled forward
//! by the next run before anything else, so `out` ends with the old outputs or
//! the new ones, never a mixture.
//!
//! Nothing is written or removed through a symlink: `out`'s `logs/`, `plots/`,
//! manifest and journal are refused when they are symlinks, and a file is
//! removed only when it is the very file a run published (same device, inode,
//! size and modification time as its manifest entry records).

use crate::error::Error;
use std::fs::Metadata;
use std::os::unix::fs::MetadataExt;
use std::path::{Component, Path, PathBuf};

/// The name of the staging directory inside an output directory.
pub const STAGING_DIR: &str = ".monodrive-staging";

/// A committed run's staging directory while its files are moved into place.
pub const PUBLISHING_DIR: &str = ".monodrive-publishing";

/// The name of the manifest in an output directory.
pub const MANIFEST_FILE: &str = ".monodrive-manifest";

/// In [`PUBLISHING_DIR`]: the new manifest, and the old entries to remove.
const NEXT_MANIFEST: &str = "manifest";
const REMOVE_LIST: &str = "remove";

/// The folders of `out` that runs write into.
const FOLDERS: [&str; 2] = ["logs", "plots"];

/// A run's outputs, written under `out/`[`STAGING_DIR`] and moved into `out`
/// by [`Staging::publish`]; dropped unpublished (an error), they are removed.
/// Start it with `out` locked ([`super::OutputLock`]).
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    published: bool,
}

impl Staging {
    /// An empty staging directory for `out`, once what a killed run left is
    /// dealt with: its publish completed, its staging and temporary files removed.
    pub fn start(out: &Path) -> Result<Self, Error> {
        refuse_symlinks(out)?;
        roll_forward(out)?;
        remove_temporaries(out)?;
        let dir = out.join(STAGING_DIR);
        if dir.symlink_metadata().is_ok() {
            remove_path(&dir)?;
        }
        std::fs::create_dir(&dir).map_err(|e| Error::io(&dir, e))?;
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

    /// Publishes every file of `manifest` that was staged, and makes it `out`'s
    /// manifest. With `complete`, the files the previous manifest lists that
    /// this run did not write are removed; without, they stay listed for the
    /// next complete run to remove.
    pub fn publish(mut self, manifest: &Manifest, complete: bool) -> Result<(), Error> {
        let previous = read_entries(&self.out.join(MANIFEST_FILE))?;
        let mut next = Vec::new();
        for file in &manifest.files {
            let staged = self.dir.join(file);
            if let Ok(meta) = staged.symlink_metadata() {
                next.push(Entry {
                    path: file.clone(),
                    id: Some(Identity::of(&meta)),
                });
            }
        }
        let (carried, removed): (Vec<Entry>, Vec<Entry>) = previous
            .into_iter()
            .filter(|old| !next.iter().any(|e| e.path == old.path))
            .partition(|_| !complete);
        next.extend(carried);
        super::write_atomically(&self.dir.join(NEXT_MANIFEST), text(&next).as_bytes())?;
        super::write_atomically(&self.dir.join(REMOVE_LIST), text(&removed).as_bytes())?;
        let publishing = self.out.join(PUBLISHING_DIR);
        std::fs::rename(&self.dir, &publishing).map_err(|e| Error::io(&publishing, e))?;
        self.published = true;
        roll_forward(&self.out)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.published {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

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
}

/// A file as a run published it: where, and which file it was.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Entry {
    path: PathBuf,
    /// None for an entry without one (a manifest of an earlier version): such
    /// a file is never removed.
    id: Option<Identity>,
}

/// Which file a path held when it was published; a rename keeps all four.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Identity {
    dev: u64,
    ino: u64,
    size: u64,
    mtime_ns: i128,
}

impl Identity {
    fn of(meta: &Metadata) -> Self {
        Self {
            dev: meta.dev(),
            ino: meta.ino(),
            size: meta.size(),
            mtime_ns: meta.mtime() as i128 * 1_000_000_000 + meta.mtime_nsec() as i128,
        }
    }

    fn parse(s: &str) -> Option<Self> {
        let mut f = s.split(':');
        let id = Self {
            dev: f.next()?.parse().ok()?,
            ino: f.next()?.parse().ok()?,
            size: f.next()?.parse().ok()?,
            mtime_ns: f.next()?.parse().ok()?,
        };
        f.next().is_none().then_some(id)
    }
}

/// A manifest's text: one `path<TAB>dev:ino:size:mtime_ns` line per entry.
fn text(entries: &[Entry]) -> String {
    let mut text = String::new();
    for e in entries {
        text.push_str(&e.path.to_string_lossy());
        if let Some(id) = e.id {
            text.push_str(&format!(
                "\t{}:{}:{}:{}",
                id.dev, id.ino, id.size, id.mtime_ns
            ));
        }
        text.push('\n');
    }
    text
}

/// The entries of the manifest at `path` (none if it does not exist). Entries
/// that leave the directory (`..`, absolute) or do not parse are dropped.
fn read_entries(path: &Path) -> Result<Vec<Entry>, Error> {
    if path.symlink_metadata().is_err() {
        return Ok(Vec::new());
    }
    let text = crate::input::read_text_capped(path, crate::input::MAX_TEXT_BYTES)
        .map_err(|e| Error::io(path, e))?;
    Ok(text
        .lines()
        .filter_map(|line| {
            let (file, id) = line.split_once('\t').unwrap_or((line, ""));
            let file = Path::new(file);
            let inside = file.components().count() > 0
                && file.components().all(|c| matches!(c, Component::Normal(_)));
            inside.then(|| Entry {
                path: file.to_path_buf(),
                id: Identity::parse(id),
            })
        })
        .collect())
}

/// Completes the publish a killed run committed (its [`PUBLISHING_DIR`] is
/// there): moves its remaining files into place, removes the old files it
/// listed, puts its manifest in place. Each step can be repeated.
fn roll_forward(out: &Path) -> Result<(), Error> {
    let dir = out.join(PUBLISHING_DIR);
    if dir.symlink_metadata().is_err() {
        return Ok(());
    }
    let next = dir.join(NEXT_MANIFEST);
    if next.symlink_metadata().is_ok() {
        for entry in read_entries(&next)? {
            let from = dir.join(&entry.path);
            if from.symlink_metadata().is_ok() {
                let to = out.join(&entry.path);
                own_parent(out, &entry.path)?;
                std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
            }
        }
        for entry in read_entries(&dir.join(REMOVE_LIST))? {
            remove_if_published(out, &entry)?;
        }
        let manifest = out.join(MANIFEST_FILE);
        std::fs::rename(&next, &manifest).map_err(|e| Error::io(&manifest, e))?;
    }
    std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))
}

/// Removes `out/entry` if it is the file the entry records, through no symlink.
fn remove_if_published(out: &Path, entry: &Entry) -> Result<(), Error> {
    let Some(id) = entry.id else {
        return Ok(());
    };
    if !parents_are_own(out, &entry.path) {
        return Ok(());
    }
    let path = out.join(&entry.path);
    match path.symlink_metadata() {
        Ok(meta) if meta.is_file() && Identity::of(&meta) == id => {
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))
        }
        _ => Ok(()),
    }
}

/// The folders between `out` and the file `rel`, outermost first.
fn folders_to(out: &Path, rel: &Path) -> Vec<PathBuf> {
    let mut folders: Vec<PathBuf> = rel
        .parent()
        .into_iter()
        .flat_map(Path::ancestors)
        .filter(|p| !p.as_os_str().is_empty())
        .map(|p| out.join(p))
        .collect();
    folders.reverse();
    folders
}

/// Whether every folder between `out` and `rel` is a directory, not a symlink.
fn parents_are_own(out: &Path, rel: &Path) -> bool {
    folders_to(out, rel)
        .iter()
        .all(|at| at.symlink_metadata().is_ok_and(|m| m.is_dir()))
}

/// Creates the folders between `out` and `rel` that are missing; an error if
/// one is a symlink or not a directory.
fn own_parent(out: &Path, rel: &Path) -> Result<(), Error> {
    for at in folders_to(out, rel) {
        match at.symlink_metadata() {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(not_own(&at)),
            Err(_) => std::fs::create_dir(&at).map_err(|e| Error::io(&at, e))?,
        }
    }
    Ok(())
}

/// Refuses an `out` whose folders, manifest or journal are symlinks (or its
/// folders not directories): monodrive writes and removes only its own files.
fn refuse_symlinks(out: &Path) -> Result<(), Error> {
    for name in FOLDERS {
        let path = out.join(name);
        if let Ok(m) = path.symlink_metadata() {
            if !m.is_dir() {
                return Err(not_own(&path));
            }
        }
    }
    for name in [MANIFEST_FILE, PUBLISHING_DIR] {
        let path = out.join(name);
        if path
            .symlink_metadata()
            .is_ok_and(|m| m.file_type().is_symlink())
        {
            return Err(not_own(&path));
        }
    }
    Ok(())
}

fn not_own(path: &Path) -> Error {
    Error::Io {
        file: path.display().to_string(),
        message: "is a symlink or not a directory: expected monodrive's own folder or file (it never writes or removes through a symlink); remove it or choose another --out".into(),
    }
}

/// Removes the temporary files ([`super::TEMP_SUFFIX`]) a killed run left in
/// `out` and its folders (under the lock, no other run is writing them).
fn remove_temporaries(out: &Path) -> Result<(), Error> {
    let mut dirs = vec![out.to_path_buf()];
    dirs.extend(FOLDERS.iter().map(|f| out.join(f)));
    for dir in dirs.iter().filter(|d| d.is_dir()) {
        for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
            let entry = entry.map_err(|e| Error::io(dir, e))?;
            let is_temp = entry
                .file_name()
                .to_string_lossy()
                .ends_with(super::TEMP_SUFFIX);
            let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
            if is_temp && !is_dir {
                remove_path(&entry.path())?;
            }
        }
    }
    Ok(())
}

/// Removes a file, a symlink (not its target) or a directory tree.
fn remove_path(path: &Path) -> Result<(), Error> {
    let is_dir = path.symlink_metadata().is_ok_and(|m| m.is_dir());
    let removed = if is_dir {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    removed.map_err(|e| Error::io(path, e))
}
