//! Nothing lost, nothing half-written: `--out` is locked for one run,
//! a run replaces only what runs wrote, never writes through a symlink, and an
//! interrupted run leaves valid logs and a report that says INTERRUPTED.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SMALL: &str = "tests/data/scenarios/good/small.toml";

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monodrive-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn monodrive(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn run_small(out: &Path) -> Output {
    monodrive(&["run", SMALL, "--quiet", "--out", out.to_str().unwrap()])
}

/// `inspect --check` of an MCAP log: whether it is valid.
fn log_is_valid(path: &Path) -> bool {
    monodrive(&["inspect", path.to_str().unwrap(), "--check"])
        .status
        .success()
}

/// Holds `dir`'s lock as a run would (an OS lock on the lock file), writing
/// `pid` in it; released when the returned file is dropped.
fn hold_lock(dir: &Path, pid: &str) -> std::fs::File {
    use std::os::fd::AsRawFd;
    let file = std::fs::File::create(dir.join(".monodrive.lock")).unwrap();
    std::fs::write(dir.join(".monodrive.lock"), format!("{pid}\n")).unwrap();
    // SAFETY: flock on a descriptor this test owns.
    assert_eq!(
        unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) },
        0
    );
    file
}

#[test]
fn a_second_run_into_a_held_directory_is_refused_and_a_released_lock_taken() {
    let out = scratch("lock");
    let held = hold_lock(&out, "4242");
    let refused = run_small(&out);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("in use by another monodrive run") && stderr.contains("PID 4242"),
        "{stderr}"
    );
    assert!(
        !out.join("report.md").exists(),
        "the refused run wrote a report"
    );
    // Released (its holder exited, however): a PID left in the file, even a
    // running one (this test's), does not hold it.
    drop(held);
    std::fs::write(
        out.join(".monodrive.lock"),
        format!("{}\n", std::process::id()),
    )
    .unwrap();
    let taken = run_small(&out);
    assert!(
        taken.status.success(),
        "{}",
        String::from_utf8_lossy(&taken.stderr)
    );
    assert!(out.join("report.md").is_file());
    std::fs::remove_dir_all(&out).unwrap();
}

/// `monodrive run SCENARIO --quiet --out OUT` started in the background, its
/// stderr piped.
fn spawn_run(scenario: &str, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(["run", scenario, "--quiet", "--out", out.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Starts `runs` runs together on one `--out`: how many exited 0 and how
/// many were refused as the directory being in use (anything else fails).
fn race(out: &Path, runs: usize) -> (usize, usize) {
    let children: Vec<_> = (0..runs).map(|_| spawn_run(SMALL, out)).collect();
    let (mut ran, mut refused) = (0, 0);
    for child in children {
        let done = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&done.stderr);
        match done.status.code() {
            Some(0) => ran += 1,
            Some(1) if stderr.contains("in use by another monodrive run") => refused += 1,
            other => panic!("exit {other:?}: {stderr}"),
        }
    }
    (ran, refused)
}

#[test]
fn runs_started_together_on_one_directory_run_one_at_a_time_and_publish_whole() {
    for attempt in 0..10 {
        let out = scratch(&format!("race-{attempt}"));
        // Each run takes far longer than starting both: they overlap, so the
        // lock must refuse one (150 of 150 pairs did when measured).
        let (ran, refused) = race(&out, 2);
        assert_eq!((ran, refused), (1, 1), "attempt {attempt}");
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(report["scenarios"].as_array().unwrap().len(), 1);
        assert!(log_is_valid(&out.join("logs/small.mcap")));
        let plots = std::fs::read_dir(out.join("plots")).unwrap().count();
        assert_eq!(plots, 5, "attempt {attempt}: {plots} plots");
        std::fs::remove_dir_all(&out).unwrap();
    }
}

#[test]
fn a_run_replaces_what_runs_wrote_and_nothing_else() {
    let out = scratch("manifest");
    std::fs::create_dir_all(out.join("plots")).unwrap();
    std::fs::create_dir_all(out.join("logs")).unwrap();
    // A file the user keeps among the plots, and one a previous run wrote.
    std::fs::write(out.join("plots/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("plots/old-run.svg"), "<svg/>").unwrap();
    // A manifest entry outside the directory is never followed, and one whose
    // file is not the file a run published (another identity) is not removed.
    let outside = format!("monodrive-outside-{}", std::process::id());
    std::fs::write(out.parent().unwrap().join(&outside), "not ours").unwrap();
    std::fs::write(out.join("precious.txt"), "mine too").unwrap();
    let id = |p: &str| {
        use std::os::unix::fs::MetadataExt;
        let m = out.join(p).metadata().unwrap();
        let mtime = m.mtime() as i128 * 1_000_000_000 + m.mtime_nsec() as i128;
        format!("{}:{}:{}:{mtime}", m.dev(), m.ino(), m.size())
    };
    let manifest = format!(
        "plots/old-run.svg\t{}\n../{outside}\nprecious.txt\t1:2:3:4\nplots/notes.txt\n",
        id("plots/old-run.svg")
    );
    std::fs::write(out.join(".monodrive-manifest"), manifest).unwrap();
    // The log's name is a symlink to a file elsewhere.
    let elsewhere = out.join("elsewhere.txt");
    std::fs::write(&elsewhere, "precious").unwrap();
    std::os::unix::fs::symlink(&elsewhere, out.join("logs/small.mcap")).unwrap();

    let run = run_small(&out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("plots/notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("precious.txt")).unwrap(),
        "mine too"
    );
    assert!(
        !out.join("plots/old-run.svg").exists(),
        "the previous run's plot stayed"
    );
    let outside = out.parent().unwrap().join(&outside);
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "not ours");
    std::fs::remove_file(outside).unwrap();
    assert_eq!(std::fs::read_to_string(&elsewhere).unwrap(), "precious");
    let log = out.join("logs/small.mcap");
    assert!(!log.symlink_metadata().unwrap().file_type().is_symlink());
    assert!(log_is_valid(&log));
    let manifest = std::fs::read_to_string(out.join(".monodrive-manifest")).unwrap();
    let listed = |f: &str| manifest.lines().any(|l| l.split('\t').next() == Some(f));
    assert!(listed("logs/small.mcap"), "{manifest}");
    assert!(listed("report.md"), "{manifest}");
    // No temporary file is left behind.
    for dir in [&out, &out.join("logs"), &out.join("plots")] {
        for entry in std::fs::read_dir(dir).unwrap() {
            let name = entry.unwrap().file_name();
            assert!(
                !name.to_string_lossy().ends_with("tmp"),
                "{name:?} left in {dir:?}"
            );
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The whole catalog on one thread into `out`, running in the background.
fn spawn_catalog(out: &Path) -> std::process::Child {
    spawn_validate(out, &[])
}

/// `validate --quiet --jobs 1 --out OUT` with `extra` arguments, running.
fn spawn_validate(out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(["validate", "--quiet", "--jobs", "1", "--out"])
        .arg(out)
        .args(extra)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the run into `out` has staged its first finished log.
fn wait_for_first_log(out: &Path) {
    let logs = out.join(monodrive::output::STAGING_DIR).join("logs");
    let started = std::time::Instant::now();
    while started.elapsed() < std::time::Duration::from_secs(300) {
        let done = std::fs::read_dir(&logs).ok().is_some_and(|mut d| {
            d.any(|e| e.is_ok_and(|e| e.path().extension().is_some_and(|x| x == "mcap")))
        });
        if done {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    panic!("{}: no log staged in 300 s", logs.display());
}

#[test]
fn an_interrupted_validate_leaves_valid_logs_and_an_interrupted_report() {
    // validity-feet's five cells one at a time, interrupted once the first
    // has finished: one runs on to its end, three never start.
    let out = scratch("interrupt");
    let child = spawn_validate(&out, &["--scenarios", "validity-feet"]);
    wait_for_first_log(&out);
    // SAFETY: sends SIGINT to the child, which is still running (its output is piped).
    let sent = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(sent, 0);
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["interrupted"], true);
    let not_run = report["not_run"].as_array().unwrap().len();
    let finished = report["scenarios"].as_array().unwrap().len();
    assert!(
        not_run > 0 && finished > 0,
        "{not_run} not run, {finished} finished"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.starts_with("> **INTERRUPTED**"),
        "{}",
        &md[..200.min(md.len())]
    );
    let logs: Vec<PathBuf> = std::fs::read_dir(out.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(logs.len(), finished, "{logs:?}");
    for log in &logs {
        assert!(log.extension().is_some_and(|e| e == "mcap"), "{log:?}");
        assert!(log_is_valid(log), "{log:?} is not a valid MCAP");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// A small tmpfs mounted for one test, unmounted when dropped; `None` where the
/// machine does not allow it (mounting needs root).
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(name: &str, kib: u32) -> Option<Self> {
        let dir = scratch(name);
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"])
            .arg(&dir)
            .status()
            .is_ok_and(|s| s.success());
        mounted.then_some(Self(dir))
    }

    /// Fills the disk with a file, then shortens it to leave `bytes` free.
    fn fill_but(&self, bytes: u64) {
        let path = self.0.join("filler");
        let mut file = std::fs::File::create(&path).unwrap();
        let chunk = vec![0u8; 4096];
        while std::io::Write::write_all(&mut file, &chunk).is_ok() {}
        let size = file.metadata().unwrap().len();
        file.set_len(size.saturating_sub(bytes)).unwrap();
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every file under `dir` (recursively) with its bytes, lock and manifest aside.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(snapshot(&path));
        } else if !path.ends_with(".monodrive.lock") {
            files.push((path.clone(), std::fs::read(&path).unwrap()));
        }
    }
    files.sort();
    files
}

#[test]
fn a_full_disk_at_any_byte_says_so_and_leaves_the_previous_run_as_it_was() {
    let Some(disk) = SmallDisk::mount("full-disk", 2048) else {
        eprintln!("skipped: this machine does not allow mounting a tmpfs (needs root)");
        return;
    };
    let out = disk.0.join("out");
    let first = run_small(&out);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = snapshot(&out);
    // Free space from none to most of what a run writes (the log is ~340 kB,
    // the plots and report ~150 kB): the disk fills inside the log's chunks,
    // its summary, a plot, the report or the manifest.
    for free in [
        0u64, 1, 4096, 20_000, 65_536, 150_000, 250_000, 330_000, 345_000, 400_000, 450_000,
    ] {
        disk.fill_but(free);
        let second = run_small(&out);
        let stderr = String::from_utf8_lossy(&second.stderr);
        assert_eq!(second.status.code(), Some(1), "{free} bytes free: {stderr}");
        assert!(
            stderr.contains("No space left on device") && stderr.contains(out.to_str().unwrap()),
            "{free} bytes free: {stderr}"
        );
        assert!(
            snapshot(&out) == before,
            "{free} bytes free: the previous run's files changed"
        );
        for entry in std::fs::read_dir(&out).unwrap() {
            let name = entry.unwrap().file_name().to_string_lossy().into_owned();
            assert!(
                !name.ends_with("tmp") && !name.starts_with(".monodrive-staging"),
                "{free} bytes free: {name} left behind"
            );
        }
        std::fs::remove_file(disk.0.join("filler")).unwrap();
    }
}

#[test]
fn a_second_interrupt_exits_at_once_and_leaves_the_previous_run_as_it_was() {
    let out = scratch("interrupt-twice");
    let first = run_small(&out);
    assert!(first.status.success());
    let report = std::fs::read(out.join("report.json")).unwrap();
    let log = std::fs::read(out.join("logs/small.mcap")).unwrap();
    let child = spawn_catalog(&out);
    let pid = child.id() as libc::pid_t;
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let started = std::time::Instant::now();
    for _ in 0..2 {
        // SAFETY: signals the child, which is still running (its output is piped).
        assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let done = child.wait_with_output().unwrap();
    assert_eq!(done.status.code(), Some(130));
    assert!(
        started.elapsed() < std::time::Duration::from_secs(2),
        "the second signal did not stop the run at once"
    );
    // Nothing of the stopped run was published.
    assert_eq!(std::fs::read(out.join("report.json")).unwrap(), report);
    assert_eq!(std::fs::read(out.join("logs/small.mcap")).unwrap(), log);
    assert_eq!(std::fs::read_dir(out.join("logs")).unwrap().count(), 1);
    // The next run clears what the stopped one left (its lock, its staging).
    let next = run_small(&out);
    assert!(
        next.status.success(),
        "{}",
        String::from_utf8_lossy(&next.stderr)
    );
    assert!(!out.join(".monodrive-staging").exists());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn two_identical_runs_write_byte_identical_logs() {
    // The mcap writer emits the summary's schemas and channels in a HashMap's
    // order; monodrive sorts them, so the bytes depend only on the run.
    let (a, b) = (scratch("same-a"), scratch("same-b"));
    for out in [&a, &b] {
        assert!(run_small(out).status.success());
    }
    let read = |d: &Path| std::fs::read(d.join("logs/small.mcap")).unwrap();
    assert!(read(&a) == read(&b), "the logs differ");
    assert!(log_is_valid(&a.join("logs/small.mcap")));
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Names of every file under `dir` (lock and manifest aside), with the bytes
/// of the logs and plots (the reports carry wall times).
fn published(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    snapshot(dir)
        .into_iter()
        .filter(|(p, _)| !p.ends_with(".monodrive-manifest"))
        .map(|(p, bytes)| {
            let keep = p.extension().is_some_and(|e| e == "mcap" || e == "svg");
            (
                p.strip_prefix(dir).unwrap().to_path_buf(),
                keep.then_some(bytes),
            )
        })
        .collect()
}

#[test]
fn a_run_killed_at_any_instant_leaves_the_old_outputs_or_the_new_ones() {
    const OTHER: &str = "tests/data/scenarios/good/static.toml";
    let run = spawn_run;
    let (old_dir, new_dir) = (scratch("kill-old"), scratch("kill-new"));
    assert!(run(SMALL, &old_dir).wait().unwrap().success());
    let started = std::time::Instant::now();
    assert!(run(OTHER, &new_dir).wait().unwrap().success());
    let took = started.elapsed();
    let (old, new) = (published(&old_dir), published(&new_dir));
    let mut outcomes = [0usize; 2];
    // 24 instants spread over the run as timed once, then later ones until a
    // kill lands after the publish: a loaded machine runs slower than it timed.
    let fractions = (0..24).map(|k| 0.2 + k as f64 / 24.0);
    let later = (1..=8).map(|k| 1.2 * 1.5f64.powi(k));
    for (k, fraction) in fractions.chain(later).enumerate() {
        if k >= 24 && outcomes[1] > 0 {
            break;
        }
        let out = scratch("kill");
        assert!(run(SMALL, &out).wait().unwrap().success());
        let mut child = run(OTHER, &out);
        std::thread::sleep(took.mul_f64(fraction));
        let _ = child.kill();
        let _ = child.wait();
        // What the next run does first: finish a committed publish, clear the rest.
        let lock = monodrive::output::OutputLock::acquire(&out).unwrap();
        drop(monodrive::output::Staging::start(&out).unwrap());
        drop(lock);
        let now = published(&out);
        let which = [&old, &new].iter().position(|o| **o == now);
        let names: Vec<_> = now.iter().map(|(p, _)| p.clone()).collect();
        let which = which
            .unwrap_or_else(|| panic!("kill {k}: neither the old outputs nor the new: {names:?}"));
        outcomes[which] += 1;
        std::fs::remove_dir_all(&out).unwrap();
    }
    eprintln!(
        "{} kills: {} left the old outputs, {} the new",
        outcomes[0] + outcomes[1],
        outcomes[0],
        outcomes[1]
    );
    assert!(
        outcomes[0] > 0 && outcomes[1] > 0,
        "the kills did not span the publish: {outcomes:?}"
    );
    for d in [old_dir, new_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn symlinked_folders_and_manifest_in_out_are_refused_and_their_targets_untouched() {
    let out = scratch("symlinked");
    let elsewhere = scratch("symlinked-target");
    std::fs::write(elsewhere.join("small.mcap"), "the user's own").unwrap();
    std::fs::write(elsewhere.join("precious.txt"), "keep").unwrap();
    for (name, target) in [
        ("logs", elsewhere.clone()),
        ("plots", elsewhere.clone()),
        (".monodrive-manifest", elsewhere.join("precious.txt")),
    ] {
        let link = out.join(name);
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let refused = run_small(&out);
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(&link.display().to_string()) && stderr.contains("is a symlink"),
            "{name}: {stderr}"
        );
        std::fs::remove_file(&link).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(elsewhere.join("small.mcap")).unwrap(),
        "the user's own"
    );
    assert_eq!(
        std::fs::read_to_string(elsewhere.join("precious.txt")).unwrap(),
        "keep"
    );
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 2);
    assert!(run_small(&out).status.success());
    for d in [out, elsewhere] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
