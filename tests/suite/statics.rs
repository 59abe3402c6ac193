//! Hooke's law and static balance of the multibody robot: the
//! wheels' radii at rest against eq. 3.1–3.5, the loads against the weight.

use monodrive::multibody::{Settings, Summary};
use monodrive::params::Params;
use monodrive::reduced::kinetostatic::{Kinetostatic, Stance};
use monodrive::robot::{generate_urdf, load_urdf_str, Description, LoadOptions, Robot};
use monodrive::run::{simulate, SimRequest};
use monodrive::state::State;

/// Holds the carriage at `d` (pendulum hanging, motor holding α = 0) with
/// the settings for statics: the summary averages the second after the
/// carriage has settled; also returns the last sample.
fn rest(params: &Params, d: f64) -> (Summary, State) {
    let request = SimRequest {
        duration: 1.0,
        d,
        alpha_rate: 0.0,
        settings: Settings::statics(),
        ..SimRequest::default()
    };
    let run = simulate(&Robot::new(params).unwrap(), &request).unwrap();
    (run.summary, *run.samples.last().unwrap())
}

#[test]
fn hooke_at_rest_with_the_carriage_centred() {
    let p = Params::default();
    let (s, last) = rest(&p, 0.0);
    let weight = (p.m1 + p.m2) * p.g;
    let thesis = p.r0 - weight / (2.0 * p.k); // 0.07152 m
    for r in [s.r1, s.r2] {
        assert!(
            (r - thesis).abs() / thesis < 2e-3,
            "radius {r} vs r0 − (M1+M2)g/2k = {thesis}"
        );
    }
    assert!(
        ((s.load1 + s.load2) - weight).abs() / weight < 1e-3,
        "R1 + R2 = {} vs (M1+M2)g = {weight}",
        s.load1 + s.load2
    );
    assert!(
        s.max_coupling_error < 1e-4,
        "coupling error at rest {}",
        s.max_coupling_error
    );
    assert_eq!(
        (last.contacts1, last.contacts2),
        (2, 2),
        "each wheel rests on two feet"
    );
}

#[test]
fn frictionless_statics_match_the_stance_aware_kinetostatics() {
    let p = Params {
        friction: 0.0,
        ..Params::default()
    };
    let urdf = generate_urdf(&p);
    let robot = load_urdf_str(&urdf, "<generated>", &LoadOptions::default()).unwrap();
    let description = Description::from_loaded(&robot, "<generated>").unwrap();
    let model = Kinetostatic::from_description(&description, p.g);
    let stance = Stance::TwoFeet {
        feet: description.feet,
        foot_radius: description.foot_radius,
    };
    let mut rows = Vec::new();
    for d in [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3] {
        let (s, _) = rest(&p, d);
        let aware = model.solve(d, 0.0, stance).unwrap();
        let thesis = model.solve(d, 0.0, Stance::OneFoot).unwrap();
        rows.push(format!(
            "d = {d:+.1}: multibody r = {:.5}/{:.5} q = {:.5}/{:.5}; stance-aware r = {:.5}/{:.5} q = {:.5}/{:.5}; one foot {:.5}/{:.5}",
            s.r1, s.r2, s.q1, s.q2, aware.r1, aware.r2, aware.q1, aware.q2, thesis.r1, thesis.r2
        ));
        for (got, want, what) in [
            (s.r1, aware.r1, "r1"),
            (s.r2, aware.r2, "r2"),
            (s.q1, aware.q1, "q1"),
            (s.q2, aware.q2, "q2"),
        ] {
            assert!(
                (got - want).abs() / want < 0.01,
                "{what} at d = {d}: {got} vs {want}\n{}",
                rows.join("\n")
            );
        }
    }
    println!("{}", rows.join("\n"));
}

/// The largest |γ| the robot can hold at d = 0 on two feet per wheel: the
/// motor's torque is internal, so it stands only while the centre of mass,
/// M2·lp·sin γ / (M1 + M2) ahead of the shaft, stays over the feet at
/// ±q·sin(π/N) (q the hub-to-foot length, from the two-feet statics).
fn tipping_gamma(params: &Params) -> f64 {
    let d = Description::from_urdf(&generate_urdf(params), "<generated>").unwrap();
    let stance = Stance::TwoFeet {
        feet: d.feet,
        foot_radius: d.foot_radius,
    };
    let rest = Kinetostatic::from_description(&d, params.g)
        .solve(0.0, 0.0, stance)
        .unwrap();
    let half_angle = std::f64::consts::PI / f64::from(d.feet);
    let q = (rest.r1 - d.foot_radius) / half_angle.cos();
    ((d.m1 + d.m2) * q * half_angle.sin() / (d.m2 * d.lp)).asin()
}

/// |γ| the multibody measures after the motor swings the pendulum to `gamma`
/// at d = 0 and holds it for 1 s.
fn held_gamma(gamma: f64) -> f64 {
    use monodrive::run::run_static_multibody;
    use monodrive::scenario::StaticSpec;
    let robot = Robot::new(&Params::default()).unwrap();
    let spec = StaticSpec {
        d: vec![0.0],
        gamma: vec![gamma],
        hold: 1.0,
        gamma_range: [-1.0, 1.0],
        reference: Vec::new(),
        dt: Settings::default().dt,
    };
    let (points, _) = run_static_multibody(&robot, &spec, &|_| {}).unwrap();
    points[0].gamma.abs()
}

/// Why the multibody does not run the γ sweeps of Figs. 3.3–3.4:
/// a held γ can be posed only over the support, 0.41 rad at d = 0 for Table
/// 3.1 (less towards the travel's ends, where the small wheel's feet are
/// closer), and within it the statics' γ effect is below the multibody's
/// agreement with them.
#[test]
fn a_held_pendulum_stands_only_while_its_weight_is_over_the_feet() {
    let bound = tipping_gamma(&Params::default());
    println!("tipping bound {bound:.4} rad");
    // By hand from Table 3.1 (M1 = M2 = 2 kg, lp = 0.07 m, N = 16), the 1.5 mm
    // feet and the two-feet rest height 71.654 mm (`monodrive kinetostatic
    // --d 0 --variant two-feet`): q = 70.154 mm / cos(π/16) = 71.528 mm and
    // asin(4 kg · q · sin(π/16) / (2 kg · 0.07 m)) = 0.41010 rad.
    assert!((bound - 0.41010).abs() < 1e-4, "{bound}");
    // Inside the bound the pendulum stays where the motor holds it.
    let inside = held_gamma(0.8 * bound);
    assert!(
        (inside - 0.8 * bound).abs() < 0.02,
        "{inside} against {}",
        0.8 * bound
    );
    // Beyond it the robot rolls onto its next foot, and the weight comes back
    // over the support: the pendulum hangs at less than the bound.
    let beyond = held_gamma(1.25 * bound);
    println!("held at 0.8·bound: {inside:.4} rad; posed 1.25·bound, measured {beyond:.4} rad");
    assert!(beyond < bound, "{beyond} beyond the bound {bound}");
}

/// The robot on two feet, its pendulum swung forward slowly (α_d = 0.05·t),
/// at carriage position `d`: the sample where it tips onto its next pair.
fn tipping_run(d: f64) -> (Robot, monodrive::state::State) {
    use monodrive::run::{simulate, SimRequest};
    let robot = Robot::new(&Params::default()).unwrap();
    let request = SimRequest {
        duration: 14.0,
        d,
        alpha_rate: 0.05,
        sample_every: 5,
        ..SimRequest::default()
    };
    let run = simulate(&robot, &request).unwrap();
    let tip = monodrive::tipping::first_tip(&run.samples, robot.description.feet, run.drive_start)
        .expect("the robot tips");
    (robot, tip)
}

#[test]
fn a_slowly_swung_pendulum_tips_the_robot_where_its_weight_leaves_the_front_feet() {
    // Measured: 0.4117 against 0.4118 rad at d = 0, 0.3853 against 0.3854 at
    // 0.15, 0.3089 against 0.3081 at 0.3 (the small wheel's front foot is
    // nearer the shaft, so the line through the front contacts slants).
    let mut previous = f64::INFINITY;
    for d in [0.0, 0.15, 0.3] {
        let (robot, tip) = tipping_run(d);
        let law =
            monodrive::tipping::tipping_gamma(&robot.description, d, (tip.q1, tip.q2), tip.phi)
                .unwrap();
        assert!(
            (tip.gamma / law - 1.0).abs() < 0.01,
            "d = {d}: tips at γ = {:.4}, the stance's statics say {law:.4}",
            tip.gamma
        );
        assert!(
            tip.phi.abs() < 0.01,
            "d = {d}: it had rolled {} rad before tipping",
            tip.phi
        );
        assert!(tip.gamma < previous, "the carriage's lean lowers the bound");
        previous = tip.gamma;
    }
}

#[test]
fn the_catalogs_tipping_claim_judges_the_measured_tip_against_the_law() {
    // scenarios/tipping.toml's d = 0.3 cell, where the slanted front line
    // puts the law furthest from the level stance's: the claim reads the
    // first tip of the run and the law on its stance (0.50 % here).
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tipping.toml"),
    )
    .unwrap();
    let jobs = monodrive::scenario::Scenario::parse(&text, "tipping.toml").unwrap();
    let job = jobs.iter().find(|j| j.name == "tipping[d-0.3]").unwrap();
    let out = monodrive::validate::run_job(job, &|_| {});
    let judgement = &out.report.judgements[0];
    let relative = judgement.metrics[&monodrive::scenario::Metric::TipGammaRelative];
    assert!(relative < 0.01, "{relative}");
    assert_eq!(judgement.verdict.as_str(), "PASS");
    // The findings' closed-form table carries the same number and bound.
    let rows = monodrive::validate::closed_forms::closed_forms(&[out.record()]);
    assert_eq!(rows.len(), 1);
    assert_eq!(
        (rows[0].against.as_str(), rows[0].rapier),
        ("tipping", relative)
    );
    assert_eq!((rows[0].bound, rows[0].mujoco), (0.01, None));
    // The law must see the carriage: with it taken as centred, it is off by over 10 %.
    let (robot, tip) = tipping_run(0.3);
    let wrong =
        monodrive::tipping::tipping_gamma(&robot.description, 0.0, (tip.q1, tip.q2), tip.phi)
            .unwrap();
    assert!(
        (tip.gamma / wrong - 1.0).abs() > 0.1,
        "{} vs {wrong}",
        tip.gamma
    );
}
