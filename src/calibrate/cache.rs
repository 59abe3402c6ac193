//! Calibrations kept between runs: one small file per (URDF, motor speed,
//! build of monodrive), so that a second `plan` for the same robot answers at
//! once. Entries are untrusted: read under a size cap, their key and a
//! checksum over their numbers checked, and recomputed (and rewritten
//! atomically) when anything is off.

use super::{cached, Linear};
use crate::error::Error;
use crate::robot::Robot;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The largest cache entry read \[bytes\]: an entry is a few hundred.
const MAX_ENTRY_BYTES: u64 = 4096;

/// What a cache entry holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    /// CRC-32 of the URDF's text.
    urdf: u32,
    /// The motor ramp's slope \[rad/s\], to the bit.
    rate: u64,
    /// The build of monodrive that fitted it ([`build_id`]).
    build: u32,
    /// The fitted radii's c1 and c2, to the bit.
    c1: u64,
    c2: u64,
    /// CRC-32 of the fields above, so an edited entry is refused.
    crc: u32,
}

impl Entry {
    fn seal(urdf: u32, rate: u64, build: u32, linear: Linear) -> Self {
        let mut e = Self {
            urdf,
            rate,
            build,
            c1: linear.c1.to_bits(),
            c2: linear.c2.to_bits(),
            crc: 0,
        };
        e.crc = e.checksum();
        e
    }

    fn checksum(&self) -> u32 {
        let mut h = crc32fast::Hasher::new();
        h.update(&self.urdf.to_le_bytes());
        h.update(&self.rate.to_le_bytes());
        h.update(&self.build.to_le_bytes());
        h.update(&self.c1.to_le_bytes());
        h.update(&self.c2.to_le_bytes());
        h.finalize()
    }
}

/// Where a fit is used from, as `plan` reports it.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Read from this cache file.
    Cached(PathBuf),
    /// Fitted now (and written to the cache); the reason an entry was not
    /// used, if there was one that could not be.
    Fitted(Option<String>),
}

/// The radii of `robot` fitted at motor speed `rate` ([`cached`]), kept in
/// `dir` between runs: read from its entry when that entry is sound and of
/// this build, else fitted and written there atomically.
pub fn on_disk(robot: &Robot, rate: f64, dir: &Path) -> Result<(Linear, Source), Error> {
    let build = build_id()?;
    let urdf = crc32fast::hash(robot.urdf.as_bytes());
    let path = dir.join(format!(
        "calibration-{urdf:08x}-{:016x}.json",
        rate.to_bits()
    ));
    let why = match read_entry(&path) {
        Ok(Some(e)) if (e.urdf, e.rate, e.build) == (urdf, rate.to_bits(), build) => {
            let linear = Linear {
                c1: f64::from_bits(e.c1),
                c2: f64::from_bits(e.c2),
            };
            return Ok((linear, Source::Cached(path)));
        }
        Ok(Some(_)) => Some("made by another build of monodrive".to_string()),
        Ok(None) => None,
        Err(why) => Some(why),
    };
    let linear = cached(robot, rate)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let entry = Entry::seal(urdf, rate.to_bits(), build, linear);
    let text = serde_json::to_string(&entry).expect("an entry serialises");
    crate::output::write_atomically(&path, text.as_bytes())?;
    Ok((linear, Source::Fitted(why)))
}

/// The entry at `path`: None when there is none, the reason when it cannot
/// be used (unreadable, too large, not an entry, its checksum wrong).
fn read_entry(path: &Path) -> Result<Option<Entry>, String> {
    if path.symlink_metadata().is_err() {
        return Ok(None);
    }
    let text = crate::input::read_text_capped(path, MAX_ENTRY_BYTES)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let entry: Entry = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a calibration entry ({e})", path.display()))?;
    if entry.checksum() != entry.crc {
        return Err(format!(
            "{}: its checksum does not match (damaged or edited)",
            path.display()
        ));
    }
    Ok(Some(entry))
}

/// This build of monodrive: CRC-32 of the running executable, so that a
/// rebuilt harness (other physics, other numbers) never reads an older fit.
fn build_id() -> Result<u32, Error> {
    let exe = std::env::current_exe().map_err(|e| Error::Io {
        file: "the running executable".into(),
        message: e.to_string(),
    })?;
    let bytes = crate::input::read_capped(&exe, 1 << 31).map_err(|e| Error::io(&exe, e))?;
    Ok(crc32fast::hash(&bytes))
}

/// The cache directory: `$MONODRIVE_CACHE`, else `$XDG_CACHE_HOME/monodrive`,
/// else `$HOME/.cache/monodrive`; None when none is set, or when
/// `MONODRIVE_CACHE` is empty (no cache).
pub fn default_dir() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(v) = std::env::var_os("MONODRIVE_CACHE") {
        return (!v.is_empty()).then(|| PathBuf::from(v));
    }
    var("XDG_CACHE_HOME")
        .map(|x| PathBuf::from(x).join("monodrive"))
        .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache").join("monodrive")))
}
