//! `monodrive validate`: scenario files good and bad, metric
//! functions on hand-computed cases, a small end-to-end run with its report,
//! divergence, and determinism across runs and thread counts.

use monodrive::metrics::{fit_circle, path_length, rms};
use monodrive::run::{Outcome, Trajectory};
use monodrive::scenario::{catalog, load_files, Job, Metric, RunId, Scenario};
use monodrive::state::State;
use monodrive::validate::compare::{trajectory_metrics, RunFigures, Verdict};
use monodrive::validate::{run_job, validate};
use std::path::{Path, PathBuf};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenarios")
        .join(path)
}

fn fixture(name: &str) -> Vec<Job> {
    load_files(&[data(name)], Default::default()).unwrap()
}

#[test]
fn the_embedded_catalog_parses_with_one_scenario_per_thesis_simulation() {
    let jobs = catalog(None).unwrap();
    let names: std::collections::BTreeSet<_> =
        jobs.iter().map(|j| j.scenario.name.as_str()).collect();
    for fig in [
        "fig-3.2", "fig-3.3", "fig-3.4", "fig-3.5", "fig-3.7", "fig-3.9", "fig-3.11", "fig-4.2a",
        "fig-4.2b", "fig-5.2", "fig-5.5", "fig-5.7", "fig-5.9", "fig-5.11", "fig-5.13",
    ] {
        assert!(names.contains(fig), "{fig} missing from the catalog");
    }
    let mut job_names: Vec<_> = jobs.iter().map(|j| j.name.clone()).collect();
    job_names.sort();
    job_names.dedup();
    assert_eq!(job_names.len(), jobs.len(), "job names are unique");
    // The committed files are what the binary embeds.
    for job in &jobs {
        let on_disk =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(&job.file)).unwrap();
        assert_eq!(
            on_disk, job.source,
            "{} differs from its embedded copy",
            job.file
        );
    }
    let on_disk = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
        .unwrap()
        .count();
    let files: std::collections::BTreeSet<_> = jobs.iter().map(|j| j.file.as_str()).collect();
    assert_eq!(files.len(), on_disk, "every file in scenarios/ is embedded");
}

#[test]
fn cases_merge_over_the_scenario_tables() {
    let jobs = catalog(Some("validity-speed")).unwrap();
    let job = jobs
        .iter()
        .find(|j| j.name == "validity-speed[alpha_rate-3-d-0.15]")
        .unwrap();
    let spec = job.scenario.dynamic.as_ref().unwrap();
    assert_eq!(spec.duration, 3.0);
    assert!(matches!(
        spec.alpha,
        monodrive::control::AlphaProfile::Ramp { rate, .. } if rate == 3.0
    ));
    assert!(matches!(
        spec.carriage,
        monodrive::scenario::CarriageSpec::Hold { d } if d == 0.15
    ));
    // Untouched fields keep the file's values.
    assert_eq!(spec.log_rate, 100.0);
    let friction = catalog(Some("fig-3.2[friction]")).unwrap();
    assert_eq!(friction.len(), 1);
    assert_eq!(friction[0].scenario.robot.friction, 1.0);
    assert_eq!(
        friction[0].scenario.kinetostatic.as_ref().unwrap().d,
        vec![0.0, 0.3]
    );
}

#[test]
fn bad_scenarios_name_the_file_the_field_and_what_was_expected() {
    let dir = data("bad");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} lacks its `# expect:` line", path.display()));
        let err = load_files(std::slice::from_ref(&path), Default::default())
            .err()
            .unwrap_or_else(|| panic!("{} was accepted", path.display()))
            .to_string();
        let file = path.file_name().unwrap().to_string_lossy();
        assert!(
            err.contains(file.as_ref()),
            "{file}: the error does not name the file: {err}"
        );
        for part in expect.split('|') {
            assert!(err.contains(part), "{file}: expected {part:?} in: {err}");
        }
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} bad fixtures");
}

#[test]
fn rms_path_length_and_circle_fit_on_hand_computed_cases() {
    assert!((rms(&[3.0, 4.0]) - 12.5f64.sqrt()).abs() < 1e-15);
    assert_eq!(rms(&[]), 0.0);
    assert!((rms(&[-2.0; 7]) - 2.0).abs() < 1e-15);
    // A unit square walked at 1 mm steps: 4 m, whatever the resolution below a side.
    let mut square = Vec::new();
    for (x0, y0, dx, dy) in [
        (0.0, 0.0, 1.0, 0.0),
        (1.0, 0.0, 0.0, 1.0),
        (1.0, 1.0, -1.0, 0.0),
        (0.0, 1.0, 0.0, -1.0),
    ] {
        for k in 0..1000 {
            let s = f64::from(k) / 1000.0;
            square.push(State {
                x: x0 + dx * s,
                y: y0 + dy * s,
                ..State::default()
            });
        }
    }
    square.push(State::default());
    // At full resolution the length is exact; coarser, each corner is cut by a
    // chord no shorter than (1 − 1/√2) of the resolution's two legs.
    assert!((path_length(&square, 0.0) - 4.0).abs() < 1e-9);
    for resolution in [0.01, 0.5] {
        let l = path_length(&square, resolution);
        let cut = 4.0 * 2.0 * resolution * (1.0 - std::f64::consts::FRAC_1_SQRT_2);
        assert!(l <= 4.0 + 1e-9 && l >= 4.0 - cut, "{resolution}: {l}");
    }
    // Jitter of ±0.1 mm about a straight 1 m line adds 20 % at full resolution, nothing at 1 cm.
    let jittery: Vec<State> = (0..=1000)
        .map(|k| State {
            x: f64::from(k) / 1000.0,
            y: if k % 2 == 0 { 1e-4 } else { -1e-4 },
            ..State::default()
        })
        .collect();
    assert!(path_length(&jittery, 0.0) > 1.01);
    assert!((path_length(&jittery, 0.01) - 1.0).abs() < 1e-3);
    // An exact circle: centre and radius to round-off.
    let points: Vec<(f64, f64)> = (0..50)
        .map(|k| {
            let a = 0.1 * f64::from(k);
            (2.0 + 0.7 * a.cos(), -1.0 + 0.7 * a.sin())
        })
        .collect();
    let (cx, cy, r) = fit_circle(&points).unwrap();
    assert!((cx - 2.0).abs() < 1e-12 && (cy + 1.0).abs() < 1e-12 && (r - 0.7).abs() < 1e-12);
    assert!(
        fit_circle(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).is_none(),
        "collinear"
    );
}

/// Samples of a robot on a circle of radius `radius` about (0, radius) at
/// path speed `v`, heading along the path, every 0.01 s for `duration`.
fn on_circle(run: RunId, radius: f64, v: f64, duration: f64, offset: (f64, f64)) -> Trajectory {
    let samples = (0..=(duration * 100.0).round() as usize)
        .map(|k| {
            let t = k as f64 * 0.01;
            let theta = v * t / radius;
            State {
                t,
                x: radius * theta.sin() + offset.0,
                y: radius * (1.0 - theta.cos()) + offset.1,
                theta,
                ..State::default()
            }
        })
        .collect();
    Trajectory {
        run,
        samples,
        links: Default::default(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    }
}

#[test]
fn trajectory_metrics_on_hand_computed_cases() {
    let reference = on_circle(RunId::Multibody, 0.5, 0.1, 10.0, (0.0, 0.0));
    let derived = RunId::Reduced {
        variant: monodrive::reduced::Variant::Derived,
        perfect: false,
    };
    // The same circle shifted by (3, 4) mm: every distance is 5 mm, headings equal.
    let shifted = on_circle(derived, 0.5, 0.1, 10.0, (0.003, 0.004));
    let m = trajectory_metrics(&shifted, &reference, 0.0, 16);
    for metric in [
        Metric::PositionRms,
        Metric::PositionMax,
        Metric::PositionFinal,
    ] {
        assert!(
            (m[&metric] - 0.005).abs() < 1e-12,
            "{metric:?} = {}",
            m[&metric]
        );
    }
    assert!(m[&Metric::HeadingMax] < 1e-12);
    // Path 1 m, so the final error relative to it is 0.5 %.
    assert!((m[&Metric::PositionFinalRelative] - 0.005).abs() < 1e-4);
    // A circle of twice the radius at the same speed: half the heading change,
    // radius +100 %; heading error grows linearly, so its RMS is final/√3.
    let wide = on_circle(derived, 1.0, 0.1, 10.0, (0.0, 0.0));
    let m = trajectory_metrics(&wide, &reference, 0.0, 16);
    assert!((m[&Metric::HeadingChangeRelative] - 0.5).abs() < 1e-9);
    assert!((m[&Metric::TurningRadiusRelative] - 1.0).abs() < 1e-3);
    assert!((m[&Metric::PathLengthRelative]).abs() < 1e-3);
    let final_heading = 2.0 - 1.0;
    assert!((m[&Metric::HeadingFinal] - final_heading).abs() < 1e-12);
    assert!((m[&Metric::HeadingRms] - final_heading / 3f64.sqrt()).abs() < 3e-3);
    let figures = RunFigures::new(&reference.samples, 10.0, 0.0);
    assert!((figures.turning_radius.unwrap() - 0.5).abs() < 1e-3);
    assert!((figures.fitted_radius.unwrap() - 0.5).abs() < 1e-9);
}

#[test]
fn a_scenario_on_a_urdf_file_runs_that_robot() {
    // own_urdf.toml names feet12_travel025.urdf, which `urdf --set feet=12 --set
    // carriage_travel=0.25` generates: the same scenario on those parameters
    // gives the same numbers to the bit, and Table 3.1's 16 feet do not.
    let file = data("good/own_urdf.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let on_parameters = |robot: &str| {
        let text = text.replace("urdf = \"../../urdf/feet12_travel025.urdf\"", "");
        Scenario::parse(&format!("{text}\n[robot]\n{robot}"), "own_urdf.toml").unwrap()
    };
    let metrics = |jobs: &[Job]| {
        let out = run_job(&jobs[0], &|_| {});
        assert!(out.report.error.is_none(), "{:?}", out.report.error);
        let bits = |(m, v): (&Metric, &f64)| (*m, v.to_bits());
        out.report.judgements[0]
            .metrics
            .iter()
            .map(bits)
            .collect::<Vec<_>>()
    };
    let from_file = metrics(&fixture("good/own_urdf.toml"));
    assert_eq!(
        from_file,
        metrics(&on_parameters("feet = 12\ncarriage_travel = 0.25\n"))
    );
    assert_ne!(
        from_file,
        metrics(&on_parameters("carriage_travel = 0.25\n"))
    );
}

#[test]
fn a_small_scenario_runs_end_to_end_and_writes_its_report() {
    let jobs = fixture("good/small.toml");
    let out = std::env::temp_dir().join(format!("monodrive-validate-{}", std::process::id()));
    let outputs = validate(&jobs, 2, false, None).unwrap();
    let records = monodrive::validate::report::draw(&out, &outputs, Default::default()).unwrap();
    monodrive::validate::report::write(&out, &records, 0.0, &[]).unwrap();
    let report = &outputs[0].report;
    assert!(report.error.is_none(), "{:?}", report.error);
    assert_eq!(report.judgements.len(), 2);
    for j in &report.judgements {
        assert!(
            j.verdict.is_expected(j.expected),
            "{} vs {}: {:?}",
            j.model,
            j.against,
            j.verdict
        );
    }
    // Both models sampled at 100 Hz over 1.5 s; the multibody's energy books balance
    // to what it dissipates (> 0: it is passive but for its servos, and the servo
    // work is what Rapier applied, at the default 2 substeps).
    for run in &report.runs {
        assert_eq!(run.samples, 151, "{}", run.run);
        assert!((run.simulated - 1.5).abs() < 1e-9);
    }
    let mb = report.runs.iter().find(|r| r.run == "multibody").unwrap();
    let energy = mb.energy.unwrap();
    assert!(
        energy.dissipated > 0.0,
        "the multibody created {} J",
        -energy.dissipated
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["scenarios"][0]["name"], "small");
    assert_eq!(json["scenarios"][0]["judgements"][0]["verdict"], "PASS");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.starts_with("# monodrive validation report"));
    assert!(md.contains("## Findings") && md.contains("### small"));
    for plot in [
        "small-path.svg",
        "small-error.svg",
        "small-heading.svg",
        "small-radii.svg",
    ] {
        let svg = std::fs::read_to_string(out.join("plots").join(plot)).unwrap();
        assert!(svg.contains("<svg") && svg.contains("polyline"), "{plot}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_kinetostatic_scenario_measures_hookes_law_on_the_multibody() {
    let out = run_job(&fixture("good/static.toml")[0], &|_| {});
    let r = &out.report;
    assert!(r.error.is_none(), "{:?}", r.error);
    assert_eq!(
        r.judgements[0].verdict,
        Verdict::Pass,
        "{:?}",
        r.judgements[0].metrics
    );
    // At d = 0 each spring carries half the weight: r = r0 − (M1 + M2)g/2k on one
    // foot, cos(π/16) of the spring on two; the measured loads sum to the weight.
    let p = &r.points["multibody"][0];
    assert!(((p.load1 + p.load2) - 4.0 * 9.81).abs() < 0.05, "{p:?}");
    let two_feet = &r.points["two_feet"][0];
    assert!((p.r1 - two_feet.r1).abs() < 5e-4 && (p.r2 - two_feet.r2).abs() < 5e-4);
}

#[test]
fn a_diverging_run_is_stopped_reported_and_the_others_go_on() {
    // The fixture pins a coarse solver on a fast motor: one 10 ms substep with
    // one PGS iteration at 300 rad/s, which creates energy within 0.1 s. A large
    // dt alone does not do it: with the servo work booked as Rapier applies it,
    // the same solver at 1 rad/s creates 10 mJ in 3 s, within the guard's floor.
    let mut jobs = fixture("good/diverging.toml");
    jobs.extend(fixture("good/static.toml"));
    let outputs = validate(&jobs, 2, false, None).unwrap();
    let diverging = &outputs[0].report;
    let mb = diverging
        .runs
        .iter()
        .find(|r| r.run == "multibody")
        .unwrap();
    match &mb.outcome {
        Outcome::Diverged { time, message } => {
            assert!(
                *time < 0.5 && message.contains("energy"),
                "{time} {message}"
            )
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
    assert!(mb.simulated < 0.5, "it was stopped");
    assert_eq!(diverging.judgements[0].verdict, Verdict::Diverged);
    assert!(
        outputs[0].record().as_expected(),
        "the divergence was expected"
    );
    assert!(outputs[1].record().as_expected(), "the other job ran on");
}

#[test]
fn the_same_scenario_gives_identical_numbers_twice_and_on_one_or_two_threads() {
    let jobs = fixture("good/small.toml");
    let numbers = |threads| {
        let outputs = validate(&jobs, threads, false, None).unwrap();
        let r = &outputs[0];
        let samples: Vec<String> = r
            .trajectories
            .iter()
            .map(|t| serde_json::to_string(&t.samples).unwrap())
            .collect();
        (
            serde_json::to_string(&r.report.judgements).unwrap(),
            samples,
        )
    };
    let one = numbers(1);
    assert_eq!(one, numbers(1), "run twice");
    assert_eq!(one, numbers(2), "one thread against two");
}

#[test]
fn the_default_solver_settings_agree_with_the_fine_reference_and_the_study_is_written() {
    use monodrive::validate::speed_accuracy::{reference, run_study, write_study, SolverPoint};
    let jobs = fixture("good/small.toml");
    let default = SolverPoint::default_settings();
    let coarse = SolverPoint {
        dt: 5e-3,
        substeps: 1,
        pgs_iterations: 4,
    };
    let study = run_study(&jobs[0], reference(4), &[default, coarse], &|_, _| {}).unwrap();
    // 16 feet: the robot's 4 PGS iterations.
    assert_eq!(study.reference.point, reference(4));
    assert_eq!(study.reference.outcome, Outcome::Finished);
    let row = &study.rows[0];
    assert_eq!(row.outcome, Outcome::Finished);
    assert!((row.simulated_seconds - 1.5).abs() < 1e-9);
    // 1.5 s of α_d = 1·t with the carriage heading for 0.3 m: the default
    // (1 ms × 2 substeps) stays within a millimetre and 2 mrad of 0.25 ms × 2,
    // the accuracy the README claims for it. Measured 0.98 mm and 1.0 mrad at
    // Rapier patch 21 (0.75 mm when this test was written, many patches
    // earlier): the position bound has 2 % to spare, so a change that moves
    // the walk's error shows here first (`monodrive speed-accuracy --scenario
    // tests/data/scenarios/good/small.toml` prints the row).
    let e = |m| row.errors[&m];
    assert!(e(Metric::PositionRms) < 1e-3, "{:?}", row.errors);
    assert!(e(Metric::HeadingRms) < 2e-3, "{:?}", row.errors);
    assert!(
        e(Metric::R1Rms) < 1e-3 && e(Metric::R2Rms) < 1e-3,
        "{:?}",
        row.errors
    );
    // dt = 5 ms on one substep runs (its servo work booked as Rapier applied
    // it, it creates no energy) but walks further off the reference.
    assert_eq!(study.rows[1].outcome, Outcome::Finished);
    let coarse_error = study.rows[1].errors[&Metric::PositionRms];
    assert!(
        coarse_error > 3.0 * e(Metric::PositionRms),
        "{coarse_error} m"
    );
    let dir = std::env::temp_dir().join(format!("monodrive-study-{}", std::process::id()));
    write_study(&dir, &study).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("speed-accuracy.json")).unwrap())
            .unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 2);
    assert_eq!(
        json["rows"][0]["errors"]["position_rms"].as_f64().unwrap(),
        e(Metric::PositionRms)
    );
    let md = std::fs::read_to_string(dir.join("speed-accuracy.md")).unwrap();
    assert!(md.contains("**(default)**"), "{md}");
    let svg = std::fs::read_to_string(dir.join("speed-accuracy.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("position RMS error"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn thirty_two_feet_stand_on_the_default_pgs_iterations() {
    // With the mimic couplings exact, the 32-foot robot that needed 12 PGS
    // iterations while they were constraints walks on the default 4.
    let mut jobs = fixture("good/small.toml");
    jobs[0].scenario.robot.feet = 32;
    let spec = jobs[0].scenario.dynamic.as_mut().unwrap();
    (spec.duration, spec.pgs_iterations) = (0.5, None);
    let outputs = validate(&jobs, 1, false, None).unwrap();
    let mb = outputs[0]
        .report
        .runs
        .iter()
        .find(|r| r.run == "multibody")
        .unwrap();
    assert_eq!(mb.outcome, Outcome::Finished);
    assert!((mb.simulated - 0.5).abs() < 1e-9);
}

#[test]
fn a_study_whose_reference_diverges_says_so() {
    use monodrive::validate::speed_accuracy::{run_study, write_study, SolverPoint};
    // A reference as coarse as the diverging fixture's own solver (one 10 ms
    // substep, one PGS iteration, at its 300 rad/s) creates energy within 0.2 s.
    let jobs = fixture("good/diverging.toml");
    let coarse = SolverPoint {
        dt: 0.01,
        substeps: 1,
        pgs_iterations: 1,
    };
    let study = run_study(&jobs[0], coarse, &[], &|_, _| {}).unwrap();
    let Outcome::Diverged { time, .. } = study.reference.outcome else {
        panic!("the reference ran: {:?}", study.reference.outcome);
    };
    assert!(time < 0.25, "diverged at {time} s");
    let dir = std::env::temp_dir().join(format!("monodrive-study-dv-{}", std::process::id()));
    write_study(&dir, &study).unwrap();
    let md = std::fs::read_to_string(dir.join("speed-accuracy.md")).unwrap();
    assert!(
        md.contains(&format!("**The reference diverged at t = {time:.3} s")),
        "{md}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scenario_beyond_the_caps_runs_only_when_it_says_allow_large() {
    let text = std::fs::read_to_string(data("bad/huge_duration.toml")).unwrap();
    let text = text.replace("duration = 1e300", "duration = 7200.0");
    let Err(refused) = monodrive::scenario::Scenario::parse(&text, "long.toml") else {
        panic!("a 7200 s scenario was accepted");
    };
    let refused = refused.to_string();
    assert!(
        refused.contains("≤ 3600 s (allow_large = true or --allow-large lifts the cap)"),
        "{refused}"
    );
    let allowed = text.replace("thesis = ", "allow_large = true\nthesis = ");
    let jobs = monodrive::scenario::Scenario::parse(&allowed, "long.toml").unwrap();
    assert_eq!(jobs[0].scenario.dynamic.as_ref().unwrap().duration, 7200.0);
}

#[test]
fn a_grid_expands_into_its_named_cells_with_their_overrides() {
    let jobs = catalog(Some("validity-speed")).unwrap();
    assert_eq!(jobs.len(), 16, "4 × 4 cells");
    // Row-major in the file's axis order, the last axis fastest.
    assert_eq!(jobs[0].name, "validity-speed[alpha_rate-0.3-d-0.075]");
    assert_eq!(jobs[1].name, "validity-speed[alpha_rate-0.3-d-0.15]");
    assert_eq!(jobs[15].name, "validity-speed[alpha_rate-10-d-0.3]");
    for job in &jobs {
        let spec = job.scenario.dynamic.as_ref().unwrap();
        let (rate, d) = (job.grid[0].1, job.grid[1].1);
        assert_eq!(job.grid[0].0, "alpha_rate");
        assert!(
            matches!(spec.alpha, monodrive::control::AlphaProfile::Ramp { rate: r, .. } if r == rate)
        );
        assert_eq!(spec.held_d(), Some(d));
        // [[grid.where]] alpha_rate = 10 sets 8 substeps and 2 s; others keep the file's 2.
        let (substeps, duration) = match rate {
            10.0 => (8, 2.0),
            3.0 => (2, 3.0),
            1.0 => (2, 5.0),
            _ => (2, 8.0),
        };
        assert_eq!(
            (spec.substeps, spec.duration),
            (substeps, duration),
            "{}",
            job.name
        );
    }
    // A where-rule replaces the compare list of its cells only.
    let feet = catalog(Some("validity-feet")).unwrap();
    let own_claim: Vec<_> = feet
        .iter()
        .map(|j| {
            let c = &j.scenario.compare[0];
            (
                j.scenario.robot.feet,
                c.expect,
                c.why.starts_with("the edge of the claim"),
            )
        })
        .collect();
    use monodrive::scenario::Expected;
    assert_eq!(
        own_claim,
        [
            (4, Expected::Fail, false),
            (6, Expected::Inconclusive, true),
            (8, Expected::Pass, false),
            (12, Expected::Pass, false),
            (24, Expected::Pass, false)
        ]
    );
}

#[test]
fn a_three_axis_grid_gives_a_map_per_pair_of_axes_per_value_of_the_third() {
    let jobs = fixture("good/grid3.toml");
    assert_eq!(jobs.len(), 8);
    let outputs = validate(&jobs, 2, false, None).unwrap();
    let findings = monodrive::validate::findings::findings(&monodrive::validate::records(&outputs));
    type Pair = (String, String, Vec<(String, f64)>);
    let pairs: Vec<Pair> = findings
        .maps
        .iter()
        .map(|m| (m.rows.0.clone(), m.columns.0.clone(), m.fixed.clone()))
        .collect();
    let fixed = |axis: &str, v: f64| vec![(axis.to_string(), v)];
    let expected = [
        ("feet", "alpha_rate", fixed("d", 0.15)),
        ("feet", "alpha_rate", fixed("d", 0.3)),
        ("feet", "d", fixed("alpha_rate", 1.0)),
        ("feet", "d", fixed("alpha_rate", 2.0)),
        ("alpha_rate", "d", fixed("feet", 8.0)),
        ("alpha_rate", "d", fixed("feet", 12.0)),
    ];
    let expected: Vec<_> = expected
        .into_iter()
        .map(|(r, c, f)| (r.to_string(), c.to_string(), f))
        .collect();
    assert_eq!(pairs, expected);
    for m in &findings.maps {
        // Each cell is the derived judgement of the one job at those coordinates.
        for (r, row) in m.rows.1.iter().zip(&m.cells) {
            for (c, cell) in m.columns.1.iter().zip(row) {
                let at = |o: &&monodrive::validate::JobOutput| {
                    let has =
                        |axis: &str, v: f64| o.job.grid.iter().any(|g| g.0 == axis && g.1 == v);
                    has(&m.rows.0, *r)
                        && has(&m.columns.0, *c)
                        && m.fixed.iter().all(|f| has(&f.0, f.1))
                };
                let job = outputs.iter().find(at).expect("a job per cell");
                let heading = job.report.judgements[0].metrics[&Metric::HeadingRateRelative];
                let value = cell.map(|x| x.0).expect("every cell ran");
                assert!(value.is_finite(), "{} {r} {c}: {value}", m.stem());
                assert_eq!(value, heading, "{} {r} {c}", m.stem());
            }
        }
    }
}

#[test]
fn the_sweeps_parse_into_their_grids() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let all = load_files(&files, Default::default()).unwrap();
    let (envelopes, jobs): (Vec<_>, Vec<_>) =
        all.into_iter().partition(|j| j.scenario.envelope.is_some());
    let from = |file: &str| jobs.iter().filter(|j| j.file.ends_with(file)).count();
    assert_eq!(
        from("speed-d-feet.toml"),
        4 * 7 * 6,
        "sweeps/speed-d-feet.toml: feet × alpha_rate × d"
    );
    assert_eq!(
        from("rimless-softening.toml"),
        6,
        "sweeps/rimless-softening.toml: one case per k"
    );
    assert_eq!(
        from("tipping-speed.toml"),
        6 * 2,
        "sweeps/tipping-speed.toml: alpha_rate × d"
    );
    assert_eq!(
        from("rimless-steep.toml"),
        5,
        "sweeps/rimless-steep.toml: slope"
    );
    assert_eq!(
        jobs.len(),
        4 * 7 * 6 + 6 + 6 * 2 + 5,
        "no other grid sweeps"
    );
    // The envelope files: speed over three carriage positions (a [grid] of
    // envelopes), then the carriage's speed, feet, friction, k, M2 and lp,
    // one envelope each.
    let axes: Vec<(&str, &str)> = envelopes
        .iter()
        .map(|j| {
            (
                j.name.as_str(),
                j.scenario.envelope.as_ref().unwrap().axis.as_str(),
            )
        })
        .collect();
    assert_eq!(axes.len(), 3 + 6, "{axes:?}");
    assert!(axes.contains(&("envelope-carriage-speed", "d_dot")));
    assert!(axes.contains(&("envelope-speed-d[d-0.075]", "alpha_rate")));
    assert!(axes.contains(&("envelope-feet", "feet")));
    let fast_coarse = jobs
        .iter()
        .find(|j| j.name == "sweep-speed-d-feet[feet-8-alpha_rate-10-d-0.05]")
        .unwrap();
    // alpha_rate = 10's rule gives 8 substeps; feet = 8's 4 apply at the slower rates.
    assert_eq!(fast_coarse.scenario.dynamic.as_ref().unwrap().substeps, 8);
    let slow_coarse = jobs
        .iter()
        .find(|j| j.name == "sweep-speed-d-feet[feet-8-alpha_rate-3-d-0.05]")
        .unwrap();
    assert_eq!(slow_coarse.scenario.dynamic.as_ref().unwrap().substeps, 4);
}

#[test]
fn a_grid_beyond_its_cap_expands_only_when_allowed() {
    let path = data("bad/grid_too_large.toml");
    assert!(load_files(std::slice::from_ref(&path), Default::default()).is_err());
    // --allow-large does what `allow_large = true` in the file does.
    let options = monodrive::scenario::Options {
        allow_large: true,
        ..Default::default()
    };
    let jobs = load_files(&[path], options).unwrap();
    assert_eq!(jobs.len(), 11 * 11 * 11);
    assert!(jobs.iter().all(|j| j.scenario.allow_large));
}

#[test]
fn full_claims_run_only_with_full_and_the_goal_miss_is_the_distance_between_the_ends() {
    use monodrive::scenario::{catalog_with, Options};
    let full = Options {
        full: true,
        ..Default::default()
    };
    let mb_claims = |jobs: &[Job]| {
        jobs.iter()
            .flat_map(|j| &j.scenario.compare)
            .filter(|c| c.model == "multibody")
            .count()
    };
    assert_eq!(mb_claims(&catalog(Some("fig-5.*")).unwrap()), 0);
    assert_eq!(mb_claims(&catalog_with(Some("fig-5.*"), full).unwrap()), 6);
    // Without --full the plan fixture runs no multibody at all.
    let lean = load_files(&[data("good/plan.toml")], Options::default()).unwrap();
    assert!(!lean[0].scenario.runs().contains(&RunId::Multibody));

    let jobs = load_files(&[data("good/plan.toml")], full).unwrap();
    let outputs = validate(&jobs, 2, false, None).unwrap();
    let dir = std::env::temp_dir().join(format!("monodrive-plan-{}", std::process::id()));
    let records = monodrive::validate::report::draw(&dir, &outputs, false).unwrap();
    assert!(records[0].plots.iter().any(|p| p == "plan-plan.svg"));
    let findings = monodrive::validate::findings::findings(&records);
    assert_eq!(findings.plans.len(), 1);
    let end = |run: &str| {
        let r = outputs[0]
            .report
            .runs
            .iter()
            .find(|r| r.run == run)
            .unwrap();
        r.final_pose.unwrap()
    };
    let (mb, plan) = (end("multibody"), end("derived/perfect"));
    let miss = (mb.x - plan.x).hypot(mb.y - plan.y);
    let p = &findings.plans[0];
    assert!(
        (p.multibody_miss - miss).abs() < 1e-12,
        "{} against {miss}",
        p.multibody_miss
    );
    assert!((p.multibody_heading_error - (mb.theta - plan.theta).abs()).abs() < 1e-12);
    // The multibody really drove the plan: it turned, and ended near its end.
    assert!(mb.theta > 0.1 && miss < 0.2, "{mb:?} against {plan:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A start-phase ensemble's verdict: PASS only when every phase is
/// within every bound, FAIL when some metric is beyond its bound in every
/// phase, and INCONCLUSIVE when a bound lies inside a metric's spread; the
/// metrics become the means, with their spread.
#[test]
fn an_ensemble_is_inconclusive_when_its_tolerance_lies_inside_the_spread() {
    use monodrive::scenario::{Claim, Expected};
    use monodrive::validate::compare::Judgement;
    use std::collections::BTreeMap;
    let claim = Claim {
        model: RunId::Multibody,
        against: None,
        expect: Expected::Pass,
        tolerances: BTreeMap::from([(Metric::PositionFinal, 0.1)]),
        why: String::new(),
    };
    let phases = |values: &[f64]| -> Vec<BTreeMap<Metric, f64>> {
        values
            .iter()
            .map(|&v| BTreeMap::from([(Metric::PositionFinal, v), (Metric::HeadingRms, 2.0 * v)]))
            .collect()
    };
    let judge = |values: &[f64]| Judgement::ensemble(&claim, &phases(values), false);
    assert_eq!(judge(&[0.02, 0.05, 0.09]).verdict, Verdict::Pass);
    assert_eq!(judge(&[0.11, 0.2, 0.3]).verdict, Verdict::Fail);
    let straddling = judge(&[0.04, 0.08, 0.12, 0.16]);
    assert_eq!(straddling.verdict, Verdict::Inconclusive);
    assert!(!straddling.verdict.is_expected(Expected::Pass));
    assert!(straddling.verdict.is_expected(Expected::Inconclusive));
    // The metric is the mean, with s/√K and the range beside it.
    let s = straddling.spread[&Metric::PositionFinal];
    assert!((straddling.metrics[&Metric::PositionFinal] - 0.1).abs() < 1e-15);
    let sd = (0.008_f64 / 3.0).sqrt(); // Σ(v − 0.1)² = 0.008 over K − 1 = 3.
    assert!(
        (s.standard_error - sd / 2.0).abs() < 1e-15,
        "{}",
        s.standard_error
    );
    assert_eq!((s.min, s.max, s.phases), (0.04, 0.16, 4));
    // An unbounded metric gets a spread too, but no say in the verdict.
    assert!((straddling.spread[&Metric::HeadingRms].mean - 0.2).abs() < 1e-15);
    // A divergence in any phase stays a divergence.
    let diverged = Judgement::ensemble(&claim, &phases(&[0.02, 0.03]), true);
    assert_eq!(diverged.verdict, Verdict::Diverged);
}

/// `--phases K` sets K on every dynamic job whose motor ramps, and leaves the
/// kinetostatic and constant-motor jobs alone.
#[test]
fn phases_from_the_command_line_reach_every_ramped_dynamic_job() {
    use monodrive::scenario::{catalog_with, Options};
    let options = Options {
        phases: Some(3),
        ..Default::default()
    };
    let jobs = catalog_with(None, options).unwrap();
    let ramped = |j: &Job| {
        j.scenario.dynamic.as_ref().is_some_and(|d| {
            matches!(d.alpha, monodrive::control::AlphaProfile::Ramp { rate, .. } if rate != 0.0)
        })
    };
    assert!(jobs.iter().filter(|j| ramped(j)).count() > 20);
    for j in &jobs {
        if let Some(d) = &j.scenario.dynamic {
            assert_eq!(d.phases, if ramped(j) { 3 } else { 1 }, "{}", j.name);
        }
    }
    // Without it, the files say: fig-4.2a, fig-4.2b and every map cell run 8.
    let files = catalog_with(None, Options::default()).unwrap();
    let phases = |name: &str| {
        files
            .iter()
            .find(|j| j.name == name)
            .unwrap()
            .scenario
            .dynamic
            .as_ref()
            .unwrap()
            .phases
    };
    assert_eq!((phases("fig-4.2a"), phases("fig-4.2b")), (8, 8));
    let cells: Vec<&Job> = files
        .iter()
        .filter(|j| j.name.starts_with("validity-"))
        .collect();
    assert_eq!(cells.len(), 30);
    for j in cells {
        assert_eq!(phases(&j.name), 8, "{}", j.name);
    }
}

/// Cycle-averaged metrics: a walk whose heading wobbles once per
/// foot pitch of φ, θ = 0.1·t + 0.02·(1 − cos(2π·φ/pitch)), against the smooth
/// θ = 0.1·t. Over the whole window, which ends half a pitch into a step, the
/// heading change is 0.04/1.04 off; over the whole cycles it is exact, to
/// the sample spacing.
#[test]
fn cycle_averaged_rates_drop_the_step_phase_at_the_window_end() {
    // 16 feet, and φ = rate·t turns 12.5 foot pitches in 10 s.
    let pitch = std::f64::consts::TAU / 16.0;
    let rate = 12.5 * pitch / 10.0;
    let walk = |run: RunId, wobble: f64| Trajectory {
        run,
        samples: (0..=1000)
            .map(|k| {
                let t = k as f64 * 0.01;
                let phi = rate * t;
                State {
                    t,
                    x: 0.01 * t,
                    phi,
                    theta: 0.1 * t + wobble * (1.0 - (std::f64::consts::TAU * phi / pitch).cos()),
                    ..State::default()
                }
            })
            .collect(),
        links: Default::default(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    };
    let smooth = walk(
        RunId::Reduced {
            variant: monodrive::reduced::Variant::Derived,
            perfect: false,
        },
        0.0,
    );
    let m = trajectory_metrics(&smooth, &walk(RunId::Multibody, 0.02), 0.0, 16);
    assert!((m[&Metric::HeadingChangeRelative] - 0.04 / 1.04).abs() < 1e-9);
    // To the sample spacing: the cycles end at the first sample past 12 pitches.
    let rate_error = m[&Metric::HeadingRateRelative];
    assert!(rate_error < 1e-4, "{rate_error}");
    assert!(m[&Metric::SpeedRelative] < 1e-9);
    // On one foot a pitch is 2π, more than φ turns: no cycle to average over.
    let m = trajectory_metrics(&smooth, &walk(RunId::Multibody, 0.02), 0.0, 1);
    assert!(m[&Metric::HeadingRateRelative].is_nan());
}

#[test]
fn an_envelope_probe_whose_robot_cannot_stand_names_the_file_and_the_axis_value() {
    let jobs = fixture("good/envelope_collapse.toml");
    let outputs = validate(&jobs, 1, false, None).unwrap();
    let error = outputs[0].report.error.clone().unwrap_or_default();
    for part in [
        "envelope_collapse.toml",
        "envelope at k = 60",
        "cannot stand",
    ] {
        assert!(error.contains(part), "expected {part:?} in: {error}");
    }
}
