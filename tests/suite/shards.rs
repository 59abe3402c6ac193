//! A run split into shards (`validate --shard K/N`) and merged (`monodrive
//! merge`) gives the report one run gives; shards that are not one whole run
//! are refused, naming the directory and what was expected.

use monodrive::scenario::catalog;
use monodrive::validate::shard::{assign, Shard, ShardResult};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The jobs the tests shard: the feet grid's 5 cells.
/// Eight short grid cells (feet × α_d rate × d): enough jobs that every
/// shard holds some and each map spans shards.
const SCENARIOS: &str = "tests/data/scenarios/good/grid3.toml";

/// `monodrive ARGS…`: exit code, stdout and stderr.
pub(super) fn monodrive(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monodrive-shards-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `validate --scenarios SCENARIOS --out DIR --quiet` with `extra` arguments: its exit code and stderr.
fn validate_code(dir: &Path, scenarios: &str, extra: &[&str]) -> (Option<i32>, String) {
    let out = dir.display().to_string();
    let mut args = vec![
        "validate",
        "--scenarios",
        scenarios,
        "--out",
        &out,
        "--quiet",
    ];
    args.extend(extra);
    let (code, _, err) = monodrive(&args);
    (code, err)
}

/// [`validate_code`], expected to succeed.
fn validate_into(dir: &Path, scenarios: &str, extra: &[&str]) {
    let (code, err) = validate_code(dir, scenarios, extra);
    assert_eq!(code, Some(0), "{extra:?}: {err}");
}

fn run_shard(dir: &Path, shard: &str, scenarios: &str) {
    validate_into(dir, scenarios, &["--shard", shard]);
}

fn merge(dirs: &[&Path], out: &Path) -> (Option<i32>, String, String) {
    let mut args = vec!["merge".to_string()];
    args.extend(dirs.iter().map(|d| d.display().to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    monodrive(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// report.json without its wall times, which are measured, not computed.
fn report_without_wall_times(dir: &Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("wall_seconds");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = std::fs::read_to_string(dir.join("report.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    strip(&mut v);
    v
}

fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for sub in ["", "plots", "logs"] {
        for e in std::fs::read_dir(dir.join(sub)).unwrap() {
            let e = e.unwrap();
            // Dot files are the run's bookkeeping (lock, manifest), not its outputs.
            let name = e.file_name().to_string_lossy().into_owned();
            if e.file_type().unwrap().is_file() && !name.starts_with('.') {
                out.push(Path::new(sub).join(name).display().to_string());
            }
        }
    }
    out.retain(|f| !f.ends_with("shard.cbor"));
    out.sort();
    out
}

#[test]
fn three_shards_merged_give_the_report_of_one_run() {
    let root = scratch("equal");
    let one = root.join("one");
    validate_into(&one, SCENARIOS, &[]);
    let shards: Vec<PathBuf> = (0..3).map(|k| root.join(format!("s{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        run_shard(dir, &format!("{k}/3"), SCENARIOS);
    }
    let merged = root.join("merged");
    // Given in any order.
    let (code, _, err) = merge(&[&shards[2], &shards[0], &shards[1]], &merged);
    assert_eq!(code, Some(0), "{err}");
    let (a, b) = (
        report_without_wall_times(&one),
        report_without_wall_times(&merged),
    );
    assert_eq!(a["scenarios"].as_array().unwrap().len(), 8);
    assert_eq!(a, b, "the merged report.json differs from one run's");
    // The maps are drawn from cells the three shards ran between them.
    let maps = b["findings"]["maps"].as_array().unwrap();
    assert_eq!(
        maps.len(),
        6,
        "one map per pair of axes per value of the third"
    );
    assert!(maps
        .iter()
        .all(|m| m["cells"].as_array().unwrap().len() == 2));
    assert_eq!(files(&one), files(&merged));
    // Plots and logs alike, to the byte (the reports carry wall times).
    let report = |f: &str| [".json", ".md", ".html"].iter().any(|e| f.ends_with(e));
    for f in files(&one).iter().filter(|f| !report(f)) {
        let read = |d: &Path| std::fs::read(d.join(f)).unwrap();
        assert!(read(&one) == read(&merged), "{f} differs");
    }
    // Each merged log is a complete MCAP file.
    for f in files(&merged).iter().filter(|f| f.starts_with("logs/")) {
        let path = merged.join(f).display().to_string();
        let (code, _, err) = monodrive(&["inspect", "--check", &path]);
        assert_eq!(code, Some(0), "{f}: {err}");
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn shards_that_are_not_one_whole_run_are_refused() {
    let root = scratch("refused");
    let s: Vec<PathBuf> = (0..2).map(|k| root.join(format!("s{k}"))).collect();
    run_shard(&s[0], "0/2", SCENARIOS);
    run_shard(&s[1], "1/2", SCENARIOS);
    let out = root.join("merged");
    let refused = |dirs: &[&Path], expect: &[&str]| {
        let (code, _, err) = merge(dirs, &out);
        assert_eq!(code, Some(1), "{err}");
        for e in expect {
            assert!(err.contains(e), "expected {e:?} in: {err}");
        }
        assert!(
            !out.join("report.json").exists(),
            "a refused merge wrote a report"
        );
    };
    let shown = |p: &Path| p.display().to_string();
    refused(&[&s[0]], &[&shown(&s[0]), "shard(s) 1/2 missing"]);
    refused(&[&s[0], &s[0]], &["is shard 0/2, and so is", &shown(&s[0])]);
    refused(
        &[&root],
        &[
            &shown(&root),
            "cannot read shard.cbor",
            "validate --shard K/N",
        ],
    );
    // Another run's shard: other scenarios, or another count.
    let other = root.join("other");
    run_shard(&other, "1/2", "fig-3.4");
    refused(
        &[&s[0], &other],
        &[&shown(&other), "ran other scenarios than"],
    );
    let three = root.join("three");
    run_shard(&three, "1/3", SCENARIOS);
    refused(
        &[&s[0], &three],
        &["is shard 1/3, expected one of 2 shards"],
    );
    // An interrupted shard, another version, a damaged file.
    let edited = root.join("edited");
    let edit = |f: &dyn Fn(&mut ShardResult)| {
        let _ = std::fs::remove_dir_all(&edited);
        std::fs::create_dir_all(&edited).unwrap();
        let mut r = ShardResult::read(&s[1]).unwrap();
        f(&mut r);
        r.write(&edited).unwrap();
    };
    edit(&|r| {
        r.complete = false;
        r.records.pop();
    });
    refused(&[&s[0], &edited], &["was interrupted", "run it again"]);
    edit(&|r| r.version = "0.0.1".into());
    refused(&[&s[0], &edited], &["made by monodrive 0.0.1"]);
    let first = ShardResult::read(&s[0]).unwrap().records.remove(0);
    edit(&|r| r.records.push(first.clone()));
    refused(&[&s[0], &edited], &["and so does", &shown(&s[0])]);
    std::fs::write(edited.join("shard.cbor"), b"not cbor").unwrap();
    refused(&[&s[0], &edited], &["is not a monodrive shard"]);
    // The output directory may not be a shard's own.
    let (code, _, err) = merge(&[&s[0], &s[1]], &s[1]);
    assert_eq!(code, Some(1));
    assert!(err.contains("is one of the shards being merged"), "{err}");
    assert!(s[1].join("shard.cbor").exists());
    std::fs::remove_dir_all(&root).unwrap();
}

/// A one-shard run of the small scenario in `root/name`.
fn small_shard(root: &Path, name: &str) -> PathBuf {
    let dir = root.join(name);
    run_shard(&dir, "0/1", "tests/data/scenarios/good/small.toml");
    dir
}

/// `merge dir --out out`, expected to be refused with exit 1 naming `dir` and
/// each of `expect`, writing no report.
fn refused_alone(dir: &Path, out: &Path, expect: &[&str]) {
    let (code, _, err) = merge(&[dir], out);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&dir.display().to_string()), "{err}");
    for e in expect {
        assert!(err.contains(e), "expected {e:?} in: {err}");
    }
    assert!(
        !out.join("report.json").exists(),
        "a refused merge wrote a report"
    );
}

#[test]
fn a_tampered_shard_is_refused_and_nothing_outside_out_is_touched() {
    let root = scratch("tampered");
    let good = small_shard(&root, "good");
    let out = root.join("out");
    let bytes = std::fs::read(good.join("shard.cbor")).unwrap();
    let tampered = root.join("tampered");
    std::fs::create_dir_all(&tampered).unwrap();
    let plant = |b: &[u8]| std::fs::write(tampered.join("shard.cbor"), b).unwrap();
    // Single-byte flips anywhere, bytes appended, a float edited by hand.
    for k in 0..40 {
        let mut b = bytes.clone();
        b[k * (bytes.len() - 1) / 39] ^= 1 << (k % 8);
        plant(&b);
        refused_alone(&tampered, &out, &["shard.cbor"]);
    }
    plant(&[bytes.as_slice(), b"\0"].concat());
    refused_alone(&tampered, &out, &["checksum does not match"]);
    let float = bytes.iter().rposition(|&b| b == 0xfb).unwrap();
    let mut b = bytes.clone();
    b[float + 1..float + 9].copy_from_slice(&123.456f64.to_be_bytes());
    plant(&b);
    refused_alone(&tampered, &out, &["checksum does not match"]);
    // Re-sealed with valid checksums: names that leave plots/, counts and
    // indices out of range, a record that is not its job.
    let victim = root.join("victim.txt");
    std::fs::write(&victim, "important").unwrap();
    let edit = |f: &dyn Fn(&mut ShardResult)| {
        let mut r = ShardResult::read(&good).unwrap();
        f(&mut r);
        r.write(&tampered).unwrap();
    };
    for name in [
        "../../victim.txt",
        "../../../../payload.txt",
        "a/b.svg",
        ".hidden.svg",
        "x\u{1b}[2J.svg",
    ] {
        edit(&|r| r.records[0].1.plots[0] = name.into());
        refused_alone(
            &tampered,
            &out,
            &["names plot", "expected a file name inside plots/"],
        );
    }
    for (index, count) in [(5, 3), (0, usize::MAX), (0, 1 << 40), (0, 0)] {
        edit(&|r| r.shard = Shard { index, count });
        refused_alone(
            &tampered,
            &out,
            &[&format!("claims to be shard {index} of {count}")],
        );
    }
    edit(&|r| r.records[0].0 = 7);
    refused_alone(
        &tampered,
        &out,
        &["record 7: expected an index below the run's 1 jobs"],
    );
    edit(&|r| r.records[0].1.job.scenario.note.push_str(" (edited)"));
    refused_alone(&tampered, &out, &["is not job 0 of the run"]);
    // A damaged log, and a plot that is a symlink out of the shard.
    let copy = |to: &Path| {
        let _ = std::fs::remove_dir_all(to);
        assert!(Command::new("cp")
            .arg("-a")
            .arg(&good)
            .arg(to)
            .status()
            .unwrap()
            .success());
    };
    copy(&tampered);
    let log = tampered.join("logs/small.mcap");
    let mut b = std::fs::read(&log).unwrap();
    let middle = b.len() / 2;
    b[middle] ^= 0x10;
    std::fs::write(&log, b).unwrap();
    refused_alone(&tampered, &out, &["fails its check", "inspect --check"]);
    copy(&tampered);
    let plot = tampered.join("plots/small-path.svg");
    std::fs::remove_file(&plot).unwrap();
    std::os::unix::fs::symlink(&victim, &plot).unwrap();
    refused_alone(&tampered, &out, &["is a symlink"]);
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "important");
    assert!(!root.parent().unwrap().join("payload.txt").exists());
    // The untouched shard still merges.
    let (code, _, err) = merge(&[&good], &out);
    assert_eq!(code, Some(0), "{err}");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_bad_shard_argument_is_a_usage_error() {
    for bad in ["3/3", "0/0", "1", "a/b", "0/-1", "0/100001"] {
        let (code, _, err) = monodrive(&["validate", "--shard", bad]);
        assert_eq!(code, Some(2), "--shard {bad}: {err}");
        assert!(err.contains("expected K/N with 0 ≤ K < N"), "{err}");
    }
}

#[test]
fn every_job_lands_in_one_shard_and_the_shards_balance_by_cost() {
    let jobs = catalog(None).unwrap();
    let cost: Vec<f64> = jobs
        .iter()
        .map(monodrive::validate::estimated_cost)
        .collect();
    let largest = cost.iter().copied().fold(0.0, f64::max);
    for count in [1, 2, 3, 7, 64] {
        let shard_of = assign(&jobs, count);
        assert_eq!(shard_of, assign(&jobs, count), "deterministic");
        let mut held = vec![0; jobs.len()];
        let mut load = vec![0.0; count];
        for k in 0..count {
            for i in (Shard { index: k, count }).jobs(&jobs) {
                held[i] += 1;
                load[k] += cost[i];
            }
        }
        assert!(held.iter().all(|&h| h == 1), "{count} shards: {held:?}");
        // Longest-first greedy: no shard carries more than the lightest plus one job.
        let (lo, hi) = load.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
            (lo.min(l), hi.max(l))
        });
        assert!(hi <= lo + largest + 1e-9, "{count} shards: loads {load:?}");
    }
}

#[test]
fn an_envelope_gives_the_same_boundary_whatever_the_threads_and_shards() {
    let root = scratch("envelope");
    let scenarios = "tests/data/scenarios/good/envelope.toml";
    // Its far ends are expected to FAIL: whatever they give, the runs must agree.
    let run = |dir: &Path, extra: &[&str]| {
        let (code, err) = validate_code(dir, scenarios, extra);
        assert!(matches!(code, Some(0 | 3)), "{extra:?}: {err}");
    };
    let (one, serial) = (root.join("one"), root.join("serial"));
    run(&one, &["--jobs", "2"]);
    run(&serial, &["--jobs", "1"]);
    let shards: Vec<PathBuf> = (0..2).map(|k| root.join(format!("s{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        run(dir, &["--shard", &format!("{k}/2")]);
    }
    let merged = root.join("merged");
    let (code, _, err) = merge(&[&shards[1], &shards[0]], &merged);
    assert!(matches!(code, Some(0 | 3)), "{err}");
    let a = report_without_wall_times(&one);
    assert_eq!(
        a,
        report_without_wall_times(&serial),
        "--jobs 1 and 2 differ"
    );
    assert_eq!(
        a,
        report_without_wall_times(&merged),
        "the merged report differs"
    );
    let boundaries = a["findings"]["boundaries"].as_array().unwrap();
    assert_eq!(boundaries.len(), 2, "one envelope per grid cell");
    for b in boundaries {
        let probes = b["envelope"]["probes"].as_array().unwrap();
        let xs: Vec<f64> = probes.iter().map(|p| p["x"].as_f64().unwrap()).collect();
        assert!(xs.len() >= 2 && xs.len() <= 4, "{xs:?}");
        assert!(xs.windows(2).all(|w| w[0] < w[1]), "probes by x: {xs:?}");
        assert_eq!((xs[0], xs[xs.len() - 1]), (2.0, 40.0), "both ends probed");
    }
    std::fs::remove_dir_all(&root).unwrap();
}
