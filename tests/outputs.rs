//! Nothing lost, nothing half-written (issue 15): `--out` is locked for one run,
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

#[test]
fn a_second_run_into_a_held_directory_is_refused_and_a_stale_lock_taken_over() {
    let out = scratch("lock");
    let lock = out.join(".monodrive.lock");
    // Held by a running process: this test's.
    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let refused = run_small(&out);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("in use by another monodrive run")
            && stderr.contains(&std::process::id().to_string()),
        "{stderr}"
    );
    assert!(
        !out.join("report.md").exists(),
        "the refused run wrote a report"
    );
    // Held by a process that no longer runs (beyond any PID the kernel hands out).
    std::fs::write(&lock, "999999999\n").unwrap();
    let taken = run_small(&out);
    assert!(
        taken.status.success(),
        "{}",
        String::from_utf8_lossy(&taken.stderr)
    );
    assert!(out.join("report.md").is_file());
    assert!(!lock.exists(), "the lock outlived its run");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_run_replaces_what_runs_wrote_and_nothing_else() {
    let out = scratch("manifest");
    std::fs::create_dir_all(out.join("plots")).unwrap();
    std::fs::create_dir_all(out.join("logs")).unwrap();
    // A file the user keeps among the plots, and one a previous run wrote.
    std::fs::write(out.join("plots/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("plots/old-run.svg"), "<svg/>").unwrap();
    // A manifest entry outside the directory is never followed.
    let outside = format!("monodrive-outside-{}", std::process::id());
    std::fs::write(out.parent().unwrap().join(&outside), "not ours").unwrap();
    let manifest = format!("plots/old-run.svg\n../{outside}\n");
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
    assert!(
        manifest.lines().any(|l| l == "logs/small.mcap"),
        "{manifest}"
    );
    assert!(manifest.lines().any(|l| l == "report.md"), "{manifest}");
    // No temporary file is left behind.
    for dir in [&out, &out.join("logs"), &out.join("plots")] {
        for entry in std::fs::read_dir(dir).unwrap() {
            let name = entry.unwrap().file_name();
            assert!(
                !name.to_string_lossy().ends_with(".tmp"),
                "{name:?} left in {dir:?}"
            );
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The whole catalog on one thread into `out`, running in the background.
fn spawn_catalog(out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args([
            "validate",
            "--quiet",
            "--jobs",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn an_interrupted_validate_leaves_valid_logs_and_an_interrupted_report() {
    let out = scratch("interrupt");
    let child = spawn_catalog(&out);
    std::thread::sleep(std::time::Duration::from_millis(1500));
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
    assert!(!out.join(".monodrive.lock").exists());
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

#[test]
fn a_full_disk_says_so_and_leaves_the_previous_run_as_it_was() {
    let Some(disk) = SmallDisk::mount("full-disk", 400) else {
        eprintln!("skipped: this machine does not allow mounting a tmpfs (needs root)");
        return;
    };
    let out = disk.0.join("out");
    let first = monodrive(&[
        "run",
        SMALL,
        "--quiet",
        "--no-logs",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let report = std::fs::read(out.join("report.json")).unwrap();
    disk.fill_but(8192);
    let second = run_small(&out);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert_eq!(
        std::fs::read(out.join("report.json")).unwrap(),
        report,
        "the report changed"
    );
    assert!(
        !out.join("logs").exists(),
        "a log of the failed run was published"
    );
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !name.ends_with(".tmp") && name != ".monodrive-staging",
            "{name} left behind"
        );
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
