//! MuJoCo as the second multibody engine: which claims it adds,
//! how its verdicts are counted, what a missing or broken engine gives, and
//! (where a Python with `mujoco` is found) its physics against Rapier's.

use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, THESIS_DRIVE};
use monodrive::mujoco::MuJoCo;
use monodrive::multibody::Settings;
use monodrive::params::Params;
use monodrive::robot::Robot;
use monodrive::scenario::{catalog_with, Expected, Options, RunId, MUJOCO};
use monodrive::validate::compare::{Judgement, Verdict};
use std::path::{Path, PathBuf};
use std::process::Command;

fn monodrive(args: &[&str], python: &str) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .env(monodrive::mujoco::PYTHON_VARIABLE, python)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn the_second_engine_adds_reported_claims_where_it_can_run_the_drive() {
    let with = Options {
        mujoco: true,
        ..Default::default()
    };
    let jobs = catalog_with(None, with).unwrap();
    let plain = catalog_with(None, Options::default()).unwrap();
    let mut twinned = 0;
    for (job, before) in jobs.iter().zip(&plain) {
        let (claims, old) = (job.scenario.claims(), before.scenario.claims());
        let on_multibody: Vec<_> = old
            .iter()
            .filter(|c| c.against == Some(RunId::Multibody))
            .collect();
        let runs_drive = job.scenario.dynamic.as_ref().is_some_and(|d| {
            d.push.is_none()
                && !matches!(d.law, monodrive::control::MotorLaw::ComputedTorque { .. })
        });
        // The multibody's own claims against a closed form get MuJoCo's twin.
        let of_multibody: Vec<_> = old.iter().filter(|c| c.model == RunId::Multibody).collect();
        if runs_drive && on_multibody.is_empty() && !of_multibody.is_empty() {
            assert_eq!(claims.len(), old.len() + of_multibody.len(), "{}", job.name);
            for c in &of_multibody {
                let twin = claims
                    .iter()
                    .find(|t| t.model == RunId::MuJoCo && t.against == c.against)
                    .unwrap_or_else(|| panic!("{}: {:?} has no twin", job.name, c.against));
                assert_eq!(
                    (twin.expect, &twin.tolerances),
                    (Expected::Report, &c.tolerances)
                );
            }
            continue;
        }
        if !runs_drive || on_multibody.is_empty() {
            assert_eq!(claims.len(), old.len(), "{}: nothing added", job.name);
            continue;
        }
        twinned += 1;
        // Every claim against Rapier, again against MuJoCo, and the engines' difference.
        assert_eq!(
            claims.len(),
            old.len() + on_multibody.len() + 1,
            "{}",
            job.name
        );
        for c in &on_multibody {
            let twin = claims
                .iter()
                .find(|t| t.model == c.model && t.against == Some(RunId::MuJoCo))
                .unwrap_or_else(|| panic!("{}: {:?} has no twin", job.name, c.model));
            assert_eq!(
                (twin.expect, &twin.tolerances),
                (Expected::Report, &c.tolerances)
            );
        }
        let between = claims
            .iter()
            .find(|t| t.model == RunId::MuJoCo && t.against == Some(RunId::Multibody))
            .unwrap();
        assert_eq!(between.expect, Expected::Report);
        assert!(job.scenario.runs().contains(&RunId::MuJoCo));
    }
    // The maps' 29 cells and chapter 4's figures, at least; not the pushed tracking run.
    assert!(twinned >= 31, "{twinned}");
    let tracking = jobs.iter().find(|j| j.name == "tracking").unwrap();
    assert!(!tracking.scenario.runs().contains(&RunId::MuJoCo));
}

#[test]
fn a_reported_verdict_is_as_expected_whatever_it_is() {
    let claim = monodrive::scenario::Claim {
        model: RunId::MuJoCo,
        against: Some(RunId::Multibody),
        expect: Expected::Report,
        tolerances: [(monodrive::scenario::Metric::HeadingRateRelative, 0.25)].into(),
        why: String::new(),
    };
    let beyond = [(monodrive::scenario::Metric::HeadingRateRelative, 0.4)].into();
    let j = Judgement::new(&claim, beyond, false);
    assert_eq!(j.verdict, Verdict::Fail);
    assert!(j.verdict.is_expected(j.expected));
    assert_eq!(j.reading(), "reported (FAIL)");
}

#[test]
fn without_mujoco_the_run_says_why_and_uses_rapier_alone() {
    let small = "tests/data/scenarios/good/small.toml";
    let out = std::env::temp_dir().join(format!(
        "monodrive-second-engine-absent-{}",
        std::process::id()
    ));
    let out_dir = out.to_str().unwrap();
    let args = [
        "run",
        small,
        "--engines",
        "rapier,mujoco",
        "--no-logs",
        "-q",
        "-o",
        out_dir,
    ];
    let (code, stdout, stderr) = monodrive(&args, "/nonexistent/python3");
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("note: MuJoCo skipped")
            && stderr.contains("no Python at /nonexistent/python3")
            && stderr.contains("MONODRIVE_MUJOCO_PYTHON"),
        "{stderr}"
    );
    assert!(
        !stdout.contains(MUJOCO) && stdout.contains("0 of 2 verdicts not as expected"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn engines_must_include_rapier_and_name_known_engines() {
    // As every argument the library checks (a bad --scenarios glob too): status 1.
    let (code, _, stderr) = monodrive(&["validate", "--engines", "mujoco"], "python3");
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("--engines") && stderr.contains("rapier is the reference"),
        "{stderr}"
    );
    let (code, _, stderr) = monodrive(&["validate", "--engines", "rapier,bullet"], "python3");
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("`bullet`: expected rapier or mujoco"),
        "{stderr}"
    );
}

/// A stand-in for the engine's Python: answers `--version` with 0.0-test,
/// and otherwise reads the request and runs `body` (shell).
fn fake_engine(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monodrive-fake-mujoco-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let script = format!(
        "#!/bin/sh\nif [ \"$3\" = --version ]; then echo 0.0-test; exit 0; fi\ncat > /dev/null\n{body}\n"
    );
    std::fs::write(&path, script).unwrap();
    let mut perms = std::fs::metadata(&path).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o755);
    std::fs::set_permissions(&path, perms).unwrap();
    path
}

fn drive(d: f64, rate: f64) -> Inputs {
    Inputs {
        alpha: if rate == 0.0 {
            AlphaProfile::Constant { value: 0.0 }
        } else {
            AlphaProfile::Ramp { rate, start: 2.5 }
        },
        law: THESIS_DRIVE.law,
        carriage: CarriagePlan::hold(d, Robot::new(&Params::default()).unwrap().description.d_dot),
    }
}

#[test]
fn a_broken_engine_is_an_error_that_says_what_it_said() {
    let robot = Robot::new(&Params::default()).unwrap();
    let run = |path: &Path| {
        let engine = MuJoCo::at(path.to_path_buf()).unwrap();
        assert_eq!(engine.version(), "0.0-test");
        engine
            .run(&robot, &drive(0.0, 0.0), &Settings::default(), 0.01, 0.005)
            .unwrap_err()
            .to_string()
    };
    let failing = fake_engine(
        "failing",
        "echo 'Traceback ...' >&2; echo 'ValueError: no link shaft' >&2; exit 1",
    );
    let e = run(&failing);
    assert!(
        e.contains("MuJoCo (") && e.contains("ValueError: no link shaft"),
        "{e}"
    );
    let garbled = fake_engine("garbled", "echo '{\"samples\": [{\"t\"'");
    assert!(
        run(&garbled).contains("unreadable reply"),
        "{}",
        run(&garbled)
    );
    let foreign = fake_engine(
        "foreign",
        "echo '{\"samples\": [{\"t\": 0, \"bogus\": 1}], \"diverged_at\": null}'",
    );
    assert!(
        run(&foreign).contains("unknown field `bogus`"),
        "{}",
        run(&foreign)
    );
    let missing = MuJoCo::at(PathBuf::from("/nonexistent/python3")).unwrap_err();
    assert!(
        missing.contains("no Python at /nonexistent/python3"),
        "{missing}"
    );
}

#[test]
fn a_run_whose_state_goes_non_finite_has_diverged_there() {
    let robot = Robot::new(&Params::default()).unwrap();
    let reply =
        r#"{"samples": [{"t": 0, "x": 0.5}, {"t": 0.005, "contacts1": 2}], "diverged_at": 0.01}"#;
    let engine = MuJoCo::at(fake_engine("diverging", &format!("echo '{reply}'"))).unwrap();
    let run = engine
        .run(&robot, &drive(0.0, 0.0), &Settings::default(), 0.01, 0.005)
        .unwrap();
    assert_eq!((run.samples.len(), run.diverged_at), (2, Some(0.01)));
    // Fields a sample leaves out are zero.
    let (first, second) = (run.samples[0], run.samples[1]);
    assert_eq!((first.x, first.y, second.contacts1), (0.5, 0.0, 2));
}

/// The real engine, where a Python with `mujoco` is found (the venv of
/// `benches/mujoco/setup.sh` or $MONODRIVE_MUJOCO_PYTHON; not in CI).
fn real_engine() -> Option<MuJoCo> {
    // Tests run in the package's root, where the venv's relative path points.
    MuJoCo::find()
        .map_err(|why| eprintln!("skipped: {why}"))
        .ok()
}

#[test]
fn mujoco_at_rest_carries_the_weight_on_the_statics_wheels() {
    let Some(engine) = real_engine() else { return };
    let robot = Robot::new(&Params::default()).unwrap();
    let run = engine
        .run(&robot, &drive(0.3, 0.0), &Settings::default(), 4.0, 0.01)
        .unwrap();
    let window: Vec<_> = run.samples.iter().filter(|s| s.t >= 3.0).collect();
    let mean = |f: fn(&monodrive::state::State) -> f64| {
        window.iter().map(|s| f(s)).sum::<f64>() / window.len() as f64
    };
    // Newton: at rest the ground carries the robot's weight.
    let weight = (robot.description.m1 + robot.description.m2) * robot.g;
    let carried = mean(|s| s.load1 + s.load2);
    assert!(
        (carried / weight - 1.0).abs() < 0.01,
        "{carried} N for {weight} N"
    );
    // The moment balance: the carriage at d = 0.3 loads wheel 2 as the two-feet statics say.
    let kin = monodrive::reduced::kinetostatic::Kinetostatic::from_description(
        &robot.description,
        robot.g,
    );
    let stance = monodrive::reduced::kinetostatic::Stance::TwoFeet {
        feet: robot.description.feet,
        foot_radius: robot.description.foot_radius,
    };
    let statics = kin.solve(0.3, 0.0, stance).unwrap();
    let share = mean(|s| s.load2) / carried;
    let expected = statics.load2 / (statics.load1 + statics.load2);
    assert!(
        (share - expected).abs() < 0.01,
        "wheel 2 carries {share}, statics {expected}"
    );
    // The hard friction holds the small wheel's feet where the carriage's move
    // splayed them, above the frictionless stance, as Rapier's Coulomb friction
    // does (docs/convergence.md: 49 mm against 34 mm; MuJoCo's soft default
    // creeps back to 34).
    let r2 = mean(|s| s.r2);
    assert!(
        r2 > statics.r2 + 0.01,
        "r2 {r2}, frictionless statics {}",
        statics.r2
    );
    assert!(mean(|s| s.gamma).abs() < 0.01 && mean(|s| s.d) > 0.299);
}

#[test]
fn mujoco_and_rapier_drive_the_same_way_in_the_same_frames() {
    let Some(engine) = real_engine() else { return };
    let robot = Robot::new(&Params::default()).unwrap();
    let inputs = drive(0.3, 1.0);
    let mujoco = engine
        .run(&robot, &inputs, &Settings::default(), 5.0, 0.01)
        .unwrap();
    let settings = monodrive::multibody::Settings::default();
    let mut rapier = monodrive::multibody::MultibodySim::from_loaded(
        robot.load().unwrap(),
        robot.description.clone(),
        settings,
        robot.g,
        inputs,
    )
    .unwrap();
    let mut samples = Vec::new();
    rapier.run(5.0, 10, |_, s| samples.push(*s)).unwrap();
    let (m, r) = (mujoco.samples.last().unwrap(), samples.last().unwrap());
    assert_eq!(mujoco.diverged_at, None);
    assert!((m.t - r.t).abs() < 1e-9 && mujoco.samples.len() == samples.len());
    // The same frames and signs (a flipped axis would be −100 %): the same motor
    // angle (the servo follows α_d = 1·(t − 2.5)), wheels rolling forward by
    // about the same angle, and both turning left towards the small wheel.
    assert!(
        (m.alpha - r.alpha).abs() < 0.05,
        "α {} against {}",
        m.alpha,
        r.alpha
    );
    assert!(
        m.phi > 1.0 && (m.phi / r.phi - 1.0).abs() < 0.1,
        "φ {} against {}",
        m.phi,
        r.phi
    );
    assert!(
        m.x > 0.1 && (m.x / r.x - 1.0).abs() < 0.1,
        "x {} against {}",
        m.x,
        r.x
    );
    assert!(
        m.theta > 0.05 && r.theta > 0.05 && (m.theta / r.theta - 1.0).abs() < 0.3,
        "θ {} against {}",
        m.theta,
        r.theta
    );
    assert!((m.d - r.d).abs() < 1e-3, "d {} against {}", m.d, r.d);
    // γ, sensed from the pendulum's COM, is α − φ in MuJoCo too (frames.rs; the
    // shaft's tilt at d = 0.3 leaves a few mrad).
    for s in &mujoco.samples {
        let identity = s.gamma - (s.alpha - s.phi);
        assert!(
            identity.abs() < 5e-3,
            "t = {}: γ − (α − φ) = {identity}",
            s.t
        );
    }
}

/// The findings' engine table reads derived's first bounded metric against
/// each engine and the engines' difference from the judgements, and says
/// which engine derived is closer to; the reported claims stay out of the tally.
#[test]
fn the_findings_put_derived_against_both_engines_beside_their_difference() {
    let small = PathBuf::from("tests/data/scenarios/good/small.toml");
    let jobs = monodrive::scenario::load_files(&[small], Options::default()).unwrap();
    let outputs = monodrive::validate::validate(&jobs, 2, false, None).unwrap();
    let mut records = monodrive::validate::records(&outputs);
    let judgements = &mut records[0].report.judgements;
    let rapier = judgements
        .iter()
        .find(|j| j.model == "derived" && j.against == "multibody")
        .unwrap()
        .clone();
    let metric = *rapier.tolerances.keys().next().unwrap();
    let value = rapier.metrics[&metric];
    // A MuJoCo that derived misses by half as much, 30 % of the value off Rapier.
    let reported = |model: &str, against: &str, v: f64| {
        let mut j = rapier.clone();
        (j.model, j.against, j.expected) = (model.into(), against.into(), Expected::Report);
        j.metrics.insert(metric, v);
        j.verdict = Verdict::Fail;
        j
    };
    judgements.push(reported("derived", MUJOCO, 0.5 * value));
    judgements.push(reported(MUJOCO, "multibody", 0.3 * value));
    let tally = monodrive::validate::tally(&records);
    assert_eq!((tally.total(), tally.reported, tally.unexpected), (2, 2, 0));
    let findings = monodrive::validate::findings::findings(&records);
    let row = &findings.engines[0];
    assert_eq!(findings.engines.len(), 1);
    assert_eq!(row.metric, metric);
    assert_eq!(
        (row.against_rapier, row.against_mujoco, row.between_engines),
        (value, 0.5 * value, 0.3 * value)
    );
    let md = monodrive::validate::findings::markdown(&findings);
    assert!(
        md.contains("derived is closer to MuJoCo than to Rapier in 1 of 1 comparisons"),
        "{md}"
    );
    assert!(
        md.contains("less than derived's error against the reference"),
        "{md}"
    );
}

/// A scenario may name `mujoco` itself. Where MuJoCo cannot run, its run ends
/// at t = 0 with the reason, its claim is reported DIVERGED, and the job's
/// claims against Rapier are judged as ever.
#[test]
fn a_mujoco_that_cannot_run_ends_its_run_and_leaves_the_job_standing() {
    let file = "tests/data/scenarios/good/second_engine.toml";
    let out = std::env::temp_dir().join(format!(
        "monodrive-second-engine-named-{}",
        std::process::id()
    ));
    let out_dir = out.to_str().unwrap();
    let args = ["run", file, "--no-logs", "-q", "-o", out_dir];
    let (code, stdout, stderr) = monodrive(&args, "/nonexistent/python3");
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(
        stdout.contains("derived vs multibody           as expected (PASS)"),
        "{stdout}"
    );
    assert!(stdout.contains("reported (DIVERGED)"), "{stdout}");
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    let runs = report["scenarios"][0]["runs"].as_array().unwrap();
    let mujoco = runs.iter().find(|r| r["run"] == MUJOCO).unwrap();
    let message = mujoco["outcome"]["message"].as_str().unwrap();
    assert_eq!(mujoco["outcome"]["status"], "diverged");
    assert!(
        message.starts_with("MuJoCo could not run it: no Python at /nonexistent/python3"),
        "{message}"
    );
    std::fs::remove_dir_all(&out).ok();
}

/// The controls of every step are sent ahead, so a run is capped: beyond
/// 500 simulated seconds the engine refuses with the numbers, before it starts.
#[test]
fn a_run_longer_than_the_cap_is_refused_before_it_starts() {
    let robot = Robot::new(&Params::default()).unwrap();
    let never = fake_engine("never-asked", "echo 'not JSON'");
    let engine = MuJoCo::at(never).unwrap();
    let e = engine
        .run(&robot, &drive(0.0, 0.0), &Settings::default(), 501.0, 0.01)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("2004000 steps") && e.contains("beyond the 2000000"),
        "{e}"
    );
}
