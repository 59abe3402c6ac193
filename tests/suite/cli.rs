//! The `monodrive` binary: exit codes and messages on good and bad input.

use std::process::Command;

fn monodrive(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn urdf_prints_the_committed_robot() {
    let (ok, stdout, _) = monodrive(&["urdf"]);
    assert!(ok);
    assert_eq!(
        stdout,
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robot/monodrive.urdf"))
            .unwrap()
    );
    let (ok, twelve, _) = monodrive(&["urdf", "--set", "feet=12"]);
    assert!(ok && twelve.contains("foot_1_11_slide") && !twelve.contains("foot_1_12_slide"));
}

#[test]
fn urdf_check_finds_package_meshes_on_the_command_line_or_in_the_environment() {
    let panda = "tests/data/others/panda.urdf";
    // Away from its package, the URDF's meshes are not found.
    let away = std::env::temp_dir().join(format!("monodrive-away-{}", std::process::id()));
    std::fs::create_dir_all(&away).unwrap();
    std::fs::copy(panda, away.join("panda.urdf")).unwrap();
    let (ok, _, stderr) = monodrive(&["urdf", "check", away.join("panda.urdf").to_str().unwrap()]);
    std::fs::remove_dir_all(&away).unwrap();
    assert!(
        !ok && stderr.contains("package \"example-robot-data\" not found"),
        "{stderr}"
    );
    // Beside it (tests/data/others/example-robot-data/), found with a note.
    let (ok, beside, _) = monodrive(&["urdf", "check", panda]);
    assert!(
        ok && beside.contains("package \"example-robot-data\" found beside the URDF"),
        "{beside}"
    );
    let mut flag = Command::new(env!("CARGO_BIN_EXE_monodrive"));
    flag.args([
        "urdf",
        "check",
        panda,
        "--json",
        "--package-path",
        "tests/data/others",
    ]);
    let mut env = Command::new(env!("CARGO_BIN_EXE_monodrive"));
    env.args(["urdf", "check", panda, "--json"])
        .env("ROS_PACKAGE_PATH", "/nonexistent:tests/data/others");
    for mut command in [flag, env] {
        let out = command
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["shapes"]["convex hull"], 9);
        assert_eq!(report["shapes"]["box"], 8);
        assert_eq!(
            report["notes"],
            serde_json::json!([]),
            "found in a package directory"
        );
    }
}

#[test]
fn sim_runs_a_urdf_that_is_not_a_monodrive_passively_and_logs_it() {
    // The tetrahedron starts with a vertex 70.7 mm below its centroid: it is
    // raised onto the ground and rests there, losing no energy it had.
    let log = std::env::temp_dir().join(format!("monodrive-passive-{}.mcap", std::process::id()));
    let log_arg = log.to_str().unwrap();
    let (ok, stdout, stderr) = monodrive(&[
        "sim",
        "--urdf",
        "tests/data/meshes/tetrahedron.urdf",
        "--duration",
        "1",
        "--log",
        log_arg,
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("runs passively") && stdout.contains("root raised 0.0707 m"),
        "{stdout}"
    );
    let (ok, stdout, _) = monodrive(&["inspect", log_arg, "--check"]);
    assert!(ok && stdout.contains("valid"), "{stdout}");
    std::fs::remove_file(&log).unwrap();
}

#[test]
fn urdf_check_reports_the_default_robot() {
    let (ok, stdout, _) = monodrive(&["urdf", "check", "robot/monodrive.urdf", "--json"]);
    assert!(ok);
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["bodies"], 37);
    assert_eq!(report["dofs"], 40);
    assert_eq!(report["couplings"].as_array().unwrap().len(), 30);
    assert!((report["total_mass"].as_f64().unwrap() - 4.0).abs() < 1e-12);
}

#[test]
fn bad_input_exits_non_zero_with_a_message() {
    let cases: [(&[&str], &str); 24] = [
        (
            &["sim", "--set", "k=10", "--duration", "0.1"],
            "the robot cannot stand: at d = 0 m",
        ),
        (&["urdf", "check", "tests/data/bad/loop.urdf"], "loop.urdf"),
        (&["urdf", "check", "tests/data/none.urdf"], "none.urdf"),
        (&["urdf", "--set", "k=-1"], "parameter k = -1"),
        (
            &["sim", "--d", "0.5", "--duration", "0.1"],
            "parameter d = 0.5: expected |d| ≤ the carriage travel 0.3 m",
        ),
        (
            &["sim", "--w", "0", "--duration", "0.1"],
            "parameter w = 0: expected a finite number > 0",
        ),
        (
            &["sim", "--dt", "0.1", "--duration", "0.1"],
            "parameter dt = 0.1: expected a time step in [1e-6, 0.01] s",
        ),
        (
            &["sim", "--dt", "-1"],
            "parameter dt = -1: expected a time step in [1e-6, 0.01] s",
        ),
        (
            &["sim", "--dt", "1e-12"],
            "parameter dt = 1e-12: expected a time step in [1e-6, 0.01] s",
        ),
        (
            &["sim", "--duration", "-5"],
            "parameter duration = -5: expected a finite number > 0",
        ),
        (
            &["sim", "--duration", "1e12"],
            "parameter duration = 1e12: expected at most 1e8 steps",
        ),
        (
            &["validate", "--jobs", "100000"],
            "--jobs \"100000\": expected at most 256 worker threads",
        ),
        (
            &["validate", "--phases", "0"],
            "invalid value '0' for '--phases <K>'",
        ),
        (
            &["urdf", "--set", "feet=1000000"],
            "parameter feet = 1000000: expected a finite number ≥ 3 and ≤ 256",
        ),
        (
            &["urdf", "--set", "m1=1e308"],
            "parameter m1 = 1e308: expected a finite number > 0 and ≤ 1000 [kg]",
        ),
        (
            &["sim", "--substeps", "0", "--duration", "0.1"],
            "parameter substeps = 0: expected a whole number in 1..=64",
        ),
        (
            &["sim", "--pgs", "100", "--duration", "0.1"],
            "parameter pgs = 100: expected a whole number in 1..=64",
        ),
        (
            &[
                "sim",
                "--dt",
                "0.01",
                "--substeps",
                "1",
                "--pgs",
                "1",
                "--alpha-rate",
                "1",
                "--duration",
                "0.5",
            ],
            "simulation diverged at t = 0.3000 s: energy grew",
        ),
        (
            &["speed-accuracy", "--scenario", "fig-3.4"],
            "--scenario \"fig-3.4\": scenarios/fig-3.4.toml is a [kinetostatic] scenario; expected a [dynamic] one",
        ),
        (
            &[
                "plan",
                "--to",
                "1,0.5,0",
                "--calibration",
                "tests/data/bad/calibration_not_a_number.toml",
            ],
            "calibration_not_a_number.toml: field `calibrated.c1`: expected a finite number > 0",
        ),
        (
            &["calibrate", "--phases", "0"],
            "0 is not in 1..=32",
        ),
        (
            &["speed-accuracy", "--scenario", "validity-feet"],
            "--scenario \"validity-feet\": matches 5 jobs; expected one",
        ),
        (
            &[
                "sim",
                "--urdf",
                "tests/data/bad/good.urdf",
                "--duration",
                "0.1",
                "--json",
            ],
            "--samples and --json need a monodrive robot (no joint named \"motor\")",
        ),
        (
            &["urdf", "check", "tests/data/meshes/bad_accessor.urdf"],
            "bad_accessor.urdf:5: <link> \"body\": mesh \"bad_accessor.dae\"",
        ),
    ];
    for (args, expected) in cases {
        let (ok, _, stderr) = monodrive(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
}

#[test]
fn kinetostatic_prints_the_solutions_as_json() {
    let (ok, stdout, stderr) =
        monodrive(&["kinetostatic", "--d", "-0.3", "--gamma", "0.5", "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["schema_version"], 1);
    let rows = json["items"].as_array().unwrap();
    let models: Vec<&str> = rows.iter().map(|r| r["model"].as_str().unwrap()).collect();
    assert_eq!(models, ["exact", "two_feet", "as_printed", "derived"]);
    for r in rows {
        // R1 + R2 carries the weight (eq. 3.4) in the exact models; Hooke gives the loads otherwise.
        let total = r["load1"].as_f64().unwrap() + r["load2"].as_f64().unwrap();
        if r["model"] == "exact" || r["model"] == "two_feet" {
            assert!((total - 4.0 * 9.81).abs() < 1e-9, "{r}");
        }
        assert!(
            r["r2"].as_f64().unwrap() > r["r1"].as_f64().unwrap(),
            "d < 0 loads wheel 1: {r}"
        );
    }
    let (ok, stdout, _) = monodrive(&["kinetostatic", "--d", "0", "--variant", "derived"]);
    assert!(ok && stdout.contains("derived") && !stdout.contains("exact"));
}

#[test]
fn kinetostatic_rejects_bad_arguments_by_name() {
    let (ok, _, stderr) = monodrive(&["kinetostatic", "--d", "0.5"]);
    assert!(
        !ok && stderr.contains("parameter d = 0.5") && stderr.contains("carriage travel"),
        "{stderr}"
    );
    let (ok, _, stderr) = monodrive(&["kinetostatic", "--d", "0", "--gamma", "NaN"]);
    assert!(
        !ok && stderr.contains("parameter gamma") && stderr.contains("finite"),
        "{stderr}"
    );
    let (ok, _, stderr) = monodrive(&["kinetostatic", "--d", "0.1", "--set", "k=100"]);
    assert!(!ok && stderr.contains("no equilibrium"), "{stderr}");
}

#[test]
fn plan_prints_the_word_its_lengths_and_the_carriage_profile() {
    let (ok, stdout, stderr) = monodrive(&[
        "plan",
        "--to",
        "1,0.5,0",
        "--calibration",
        "tests/data/calibration.toml",
        "--json",
    ]);
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let plan = &v["plan"];
    assert_eq!(plan["word"], "LSR");
    // The default, calibrated, plans on the rolling cone of the file's fitted
    // radii at the full travel (0.3 m, track 0.6 m): R = (ls/2)·(r1 + r2)/(r1 − r2)·cos β.
    let file = std::fs::read_to_string("tests/data/calibration.toml").unwrap();
    let fitted: toml::Table = toml::from_str(&file).unwrap();
    let c = |k: &str| fitted["calibrated"][k].as_float().unwrap();
    let (r1, r2) = (c("c2") + 0.3 * c("c1"), c("c2") - 0.3 * c("c1"));
    let cone = 0.3 * (r1 + r2) / (r1 - r2) * ((r1 - r2) / 0.6).atan().cos();
    assert!((plan["radius"].as_f64().unwrap() - cone).abs() < 1e-12);
    let lengths: f64 = plan["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["length"].as_f64().unwrap())
        .sum();
    assert!((lengths - plan["length"].as_f64().unwrap()).abs() < 1e-12);
    // Real ramps: d heads for +d_max, 0, −d_max, at the carriage's d_dot.
    let targets: Vec<f64> = v["profile"]["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t[1].as_f64().unwrap())
        .collect();
    assert_eq!(targets, [0.3, 0.0, -0.3]);
    assert_eq!(v["profile"]["d_dot"], 0.15);
    assert!(v["profile"]["finished_at"].as_f64().unwrap() > 0.0);
}

#[test]
fn plan_rejects_a_malformed_pose() {
    for bad in ["1,0.5", "1,x,0", "1,2,inf"] {
        let (ok, _, stderr) = monodrive(&["plan", "--to", bad]);
        assert!(
            !ok && stderr.contains("--to") && stderr.contains("expected X,Y,THETA"),
            "{bad}: {stderr}"
        );
    }
}

#[test]
fn plan_drives_from_the_start_pose_to_the_goal_with_perfect_steps() {
    let (ok, stdout, stderr) = monodrive(&[
        "plan",
        "--from",
        "1,1,0",
        "--to",
        "2,1.5,0",
        "--transitions",
        "perfect",
        "--calibration",
        "tests/data/calibration.toml",
        "--json",
    ]);
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let end = &v["profile"]["end"];
    let (x, y, theta) = (
        end["x"].as_f64().unwrap(),
        end["y"].as_f64().unwrap(),
        end["theta"].as_f64().unwrap(),
    );
    assert!(
        (x - 2.0).abs() < 1e-6 && (y - 1.5).abs() < 1e-6 && theta.abs() < 1e-9,
        "ends at {end}"
    );
}

#[test]
fn validate_exits_3_when_a_verdict_is_not_the_expected_one() {
    let out = std::env::temp_dir().join(format!("monodrive-cli-{}", std::process::id()));
    let out_arg = out.to_str().unwrap();
    // Blessing still happens: the baseline records what was run, verdicts aside.
    let baseline = std::env::temp_dir().join(format!("monodrive-cli-{}.json", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args([
            "run",
            "tests/data/scenarios/good/unexpected.toml",
            "--quiet",
            "--out",
            out_arg,
            "--baseline",
            baseline.to_str().unwrap(),
            "--bless",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&status.stdout);
    assert_eq!(status.status.code(), Some(3), "{stdout}");
    assert!(
        stdout.contains("NOT AS EXPECTED (")
            && stdout.contains("1 of ")
            && stdout.contains("verdicts not as expected")
            && stdout.contains("heading_final"),
        "{stdout}"
    );
    assert!(out.join("report.md").is_file() && out.join("report.json").is_file());
    let blessed = std::fs::read_to_string(&baseline).unwrap();
    assert!(blessed.contains("\"unexpected\""), "{blessed}");
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_file(&baseline).unwrap();
}

#[test]
fn validate_and_run_name_what_is_wrong_with_their_arguments() {
    let (ok, _, stderr) = monodrive(&["validate", "--scenarios", "fig-9.*", "--quiet"]);
    assert!(!ok);
    assert!(
        stderr.contains("--scenarios \"fig-9.*\"") && stderr.contains("fig-4.2a"),
        "{stderr}"
    );
    let (ok, _, stderr) = monodrive(&["validate", "--scenarios", "fig-[", "--quiet"]);
    assert!(!ok && stderr.contains("not a glob pattern"), "{stderr}");
    let (ok, _, stderr) = monodrive(&["run", "no/such.toml"]);
    assert!(!ok && stderr.contains("no/such.toml"), "{stderr}");
    let (ok, _, stderr) = monodrive(&["run", "tests/data/scenarios/bad/unknown_metric.toml"]);
    assert!(
        !ok && stderr.contains("unknown_metric.toml") && stderr.contains("speed"),
        "{stderr}"
    );
}

#[test]
fn inspect_check_diagnoses_a_truncated_log_with_exit_5() {
    let dir = std::env::temp_dir().join(format!("monodrive-cli-trunc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args([
            "run",
            "tests/data/scenarios/good/static.toml",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let log = dir.join("logs/static.mcap");
    let bytes = std::fs::read(&log).unwrap();
    let truncated = dir.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let check = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(["inspect", "--check"])
        .arg(&truncated)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert_eq!(check.status.code(), Some(5), "{stdout}");
    assert!(stdout.contains("truncated"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_closed_stdout_ends_the_output_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(["urdf", "--set", "feet=64"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 64];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The reader is gone (`| head -c 64`): the rest of the URDF meets a closed pipe.
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(stderr.is_empty(), "{stderr}");
    use std::os::unix::process::ExitStatusExt;
    assert!(
        done.status.success() || done.status.signal() == Some(libc::SIGPIPE),
        "{:?}",
        done.status
    );
}

/// `-o`, `-j` and `-q` are `--out`, `--jobs` and `--quiet`; each verdict reads
/// "as expected (…)", under the count of verdicts not as expected.
#[test]
fn short_flags_and_the_verdict_wording() {
    let out = std::env::temp_dir().join(format!("monodrive-short-{}", std::process::id()));
    let dir = out.to_str().unwrap();
    let (ok, stdout, stderr) = monodrive(&[
        "run",
        "tests/data/scenarios/good/small.toml",
        "-o",
        dir,
        "-j",
        "1",
        "-q",
        "--no-logs",
    ]);
    assert!(ok, "{stderr}");
    assert!(stderr.is_empty(), "-q leaves no progress bars: {stderr}");
    assert!(stdout.contains("as expected (PASS)") && stdout.contains("as expected (FAIL)"));
    assert!(
        stdout.contains("0 of 2 verdicts not as expected"),
        "{stdout}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("**0 of 2 verdicts not as expected**"),
        "{report}"
    );
    // report.json is versioned, and has the fields docs/report-json.md lists.
    let text = std::fs::read_to_string(out.join("report.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["schema_version"], 2);
    let doc = std::fs::read_to_string("docs/report-json.md").unwrap();
    let top = json.as_object().unwrap().keys();
    let scenario = json["scenarios"][0].as_object().unwrap().keys();
    for key in top.chain(scenario) {
        let listed = doc.contains(&format!("`{key}`")) || doc.contains(&format!("`{key}[]`"));
        assert!(listed, "docs/report-json.md lacks `{key}`");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// A drive shorter than a foot pitch has no whole foot cycle to average
/// over: `sim` says so instead of printing a speed ratio of part of a step.
#[test]
fn sim_says_when_a_drive_is_too_short_for_a_whole_foot_cycle() {
    let (ok, stdout, stderr) = monodrive(&["sim", "--duration", "2"]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("too short to average whole foot cycles"),
        "{stdout}"
    );
    assert!(!stdout.contains("c2·phi_dot"), "{stdout}");
    let (ok, stdout, _) = monodrive(&["sim", "--duration", "8", "--alpha-rate", "1"]);
    assert!(ok && stdout.contains("whole foot cycles, from"), "{stdout}");
    assert!(stdout.contains("c2·phi_dot"), "{stdout}");
}

/// `sim --samples FILE` writes the drive and every sample, as
/// `benches/mujoco/side_by_side.py` reads them.
#[test]
fn sim_writes_its_samples_for_the_side_by_side_bench() {
    let path = std::env::temp_dir().join(format!("monodrive-samples-{}.json", std::process::id()));
    let file = path.to_str().unwrap();
    let (ok, _, stderr) = monodrive(&["sim", "--duration", "1", "--d", "0.1", "--samples", file]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(json["d"], 0.1);
    assert_eq!(json["dt"], 1e-3);
    let samples = json["samples"].as_array().unwrap();
    let (first, last) = (&samples[0], &samples[samples.len() - 1]);
    assert_eq!(first["t"], 0.0);
    let end = json["drive_start"].as_f64().unwrap() + 1.0;
    // Every 10th step is kept: the last sample is within 10 ms of the end.
    assert!(
        (last["t"].as_f64().unwrap() - end).abs() <= 0.01 + 1e-9,
        "{last}"
    );
    assert!(
        (last["d"].as_f64().unwrap() - 0.1).abs() < 1e-3,
        "the carriage held d"
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn every_json_output_is_an_object_with_its_schema_version() {
    // Every command prints its --json through one writer; `calibrate --json`
    // (20 s of multibody) shares it and is left out here.
    let dir = std::env::temp_dir().join(format!("monodrive-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("sim.mcap");
    let log = log.to_str().unwrap();
    let commands: [&[&str]; 5] = [
        &["sim", "--duration", "0.2", "--json", "--log", log],
        &["kinetostatic", "--d", "0.1", "--json"],
        &["urdf", "check", "robot/monodrive.urdf", "--json"],
        &[
            "plan",
            "--to",
            "1,1,0",
            "--calibration",
            "tests/data/calibration.toml",
            "--json",
        ],
        &["inspect", log, "--json"],
    ];
    for args in commands {
        let (ok, stdout, stderr) = monodrive(args);
        assert!(ok, "{args:?}: {stderr}");
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(json["schema_version"], 1, "{args:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `plan --to 2,1,0 --json` with the calibration cache in `cache`.
fn plan_cached(cache: &std::path::Path) -> (String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(["plan", "--to", "2,1,0", "--json"])
        .env("MONODRIVE_CACHE", cache)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    (String::from_utf8_lossy(&out.stdout).into_owned(), stderr)
}

/// End to end through the binary: one fit, then the cache. What the cache
/// does with a damaged, foreign or oversized entry is tested beside it
/// (`calibrate::cache`), with a fit that costs nothing.
#[test]
fn a_second_plan_reads_its_calibration_from_the_cache_and_plans_the_same_path() {
    let cache = std::env::temp_dir().join(format!("monodrive-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let (first, said) = plan_cached(&cache);
    assert!(said.contains("fitted, and cached"), "{said}");
    let (second, said) = plan_cached(&cache);
    assert!(said.contains("used the cached calibration"), "{said}");
    assert_eq!(
        first, second,
        "the cached fit plans the same path, to the bit"
    );
    std::fs::remove_dir_all(&cache).unwrap();
}
