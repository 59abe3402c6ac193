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
    kept_in(dir, &robot.urdf, rate, || cached(robot, rate))
}

/// [`on_disk`]'s policy for the fit `fit` of the robot described by `urdf` at
/// motor speed `rate`: `fit` runs only when `dir` holds no sound entry of
/// this build for them.
fn kept_in(
    dir: &Path,
    urdf: &str,
    rate: f64,
    fit: impl FnOnce() -> Result<Linear, Error>,
) -> Result<(Linear, Source), Error> {
    let build = build_id()?;
    let urdf = crc32fast::hash(urdf.as_bytes());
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
    let linear = fit()?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// `kept_in` in a fresh directory with a fit that counts its calls and
    /// returns radii whose bits the cache must give back.
    struct Probe {
        dir: PathBuf,
        fits: Cell<usize>,
    }

    const FITTED: Linear = Linear {
        c1: 0.123_456_789_012_345_6,
        c2: 0.087_654_321_098_765_4,
    };

    impl Probe {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!("monodrive-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            Self {
                dir,
                fits: Cell::new(0),
            }
        }

        fn ask(&self, rate: f64) -> Source {
            let (linear, source) = kept_in(&self.dir, "<robot/>", rate, || {
                self.fits.set(self.fits.get() + 1);
                Ok(FITTED)
            })
            .unwrap();
            assert_eq!(
                (linear.c1.to_bits(), linear.c2.to_bits()),
                (FITTED.c1.to_bits(), FITTED.c2.to_bits())
            );
            source
        }

        /// Asks at `rate` where the entry must be refused: the reason given.
        fn refit_reason(&self, rate: f64) -> String {
            match self.ask(rate) {
                Source::Fitted(Some(why)) => why,
                other => panic!("expected a refit with its reason, got {other:?}"),
            }
        }

        fn entry(&self) -> PathBuf {
            let mut entries = std::fs::read_dir(&self.dir).unwrap();
            let path = entries.next().unwrap().unwrap().path();
            assert!(entries.next().is_none(), "one entry per (URDF, rate)");
            path
        }
    }

    impl Drop for Probe {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }

    #[test]
    fn a_sound_entry_is_read_back_to_the_bit_and_fits_nothing() {
        let probe = Probe::new("cache-sound");
        assert_eq!(probe.ask(0.1), Source::Fitted(None));
        assert!(matches!(probe.ask(0.1), Source::Cached(_)));
        assert_eq!(probe.fits.get(), 1);
        // Another motor speed is another entry, fitted on its own.
        assert_eq!(probe.ask(1.0), Source::Fitted(None));
        assert_eq!(probe.fits.get(), 2);
    }

    #[test]
    fn an_edited_entry_fails_its_checksum_and_is_refitted_and_rewritten_whole() {
        let probe = Probe::new("cache-edited");
        probe.ask(0.1);
        let path = probe.entry();
        let mut value: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        value["c1"] = serde_json::json!(value["c1"].as_u64().unwrap() + 1);
        std::fs::write(&path, value.to_string()).unwrap();
        let why = probe.refit_reason(0.1);
        assert!(why.contains("checksum does not match"), "{why}");
        assert!(matches!(probe.ask(0.1), Source::Cached(_)));
        assert_eq!(probe.fits.get(), 2);
    }

    #[test]
    fn an_entry_of_another_build_or_not_an_entry_is_refitted_with_the_reason() {
        let probe = Probe::new("cache-foreign");
        probe.ask(0.1);
        let path = probe.entry();
        let entry: Entry = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let other = Entry::seal(entry.urdf, entry.rate, entry.build.wrapping_add(1), FITTED);
        std::fs::write(&path, serde_json::to_string(&other).unwrap()).unwrap();
        assert_eq!(
            probe.refit_reason(0.1),
            "made by another build of monodrive"
        );
        std::fs::write(&path, vec![b' '; MAX_ENTRY_BYTES as usize + 1]).unwrap();
        let why = probe.refit_reason(0.1);
        assert!(why.contains(&path.display().to_string()), "{why}");
        std::fs::write(&path, "{\"c1\": 1}").unwrap();
        let why = probe.refit_reason(0.1);
        assert!(why.contains("not a calibration entry"), "{why}");
        assert_eq!(probe.fits.get(), 4);
    }
}
