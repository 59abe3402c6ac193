//! The reduced dynamic models of thesis 4.1 and 5.2.2: equations of motion
//! against their Lagrangian, energy balance, constraints, the two models
//! against each other, the integrator's order, and Fig. 4.2.

use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, MotorLaw};
use monodrive::metrics::fit_circle;
use monodrive::motion::Pose;
use monodrive::params::Params;
use monodrive::reduced::dynamic::Dynamic;
use monodrive::reduced::ode::{integrate, Flow, Stepping};
use monodrive::reduced::planar::{self, Planar};
use monodrive::reduced::run::{run, Drive, ReducedModel, ReducedRun, DEFAULT_STEPPING};
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, Description};
use monodrive::state::State;

fn description() -> (Description, f64) {
    let p = Params::default();
    (
        Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap(),
        p.g,
    )
}

fn inputs(d: f64, d_dot: f64, law: MotorLaw) -> Inputs {
    Inputs {
        alpha: AlphaProfile::Ramp {
            rate: 0.1,
            start: 0.0,
        },
        law,
        carriage: CarriagePlan::hold(d, d_dot),
    }
}

const THESIS_LAW: MotorLaw = MotorLaw::Thesis { w: 10.0 };

fn drive<const N: usize>(
    model: &impl ReducedModel<N>,
    inputs: &Inputs,
    start: Pose,
    duration: f64,
    stepping: Stepping,
) -> ReducedRun {
    run(
        model,
        &Drive {
            inputs,
            commands: &[],
            d_max: 0.3,
            start,
            duration,
            sample_every: 0.1,
            stepping,
            tracker: None,
        },
    )
    .unwrap()
}

const TIGHT: Stepping = Stepping::Adaptive {
    rtol: 1e-12,
    atol: 1e-14,
};

#[test]
fn equations_of_motion_are_the_euler_lagrange_equations_of_the_lagrangian() {
    let (desc, g) = description();
    for variant in Variant::THESIS {
        let m = Dynamic::new(&desc, g, variant).unwrap();
        let q = [0.3, -0.2, 0.7, 1.1, 1.9];
        let qd = [0.05, -0.03, 0.4, 0.9, -1.3];
        let qdd = [0.2, 0.1, -0.5, 0.3, 2.0];
        let h = 1e-4;
        let l = |q: &[f64; 5], qd: &[f64; 5]| m.lagrangian(q, qd);
        let bump = |v: &[f64; 5], i: usize, e: f64| {
            let mut v = *v;
            v[i] += e;
            v
        };
        // ∂L/∂q̇_i as a function of (q, q̇), by central differences.
        let p = |i: usize, q: &[f64; 5], qd: &[f64; 5]| {
            (l(q, &bump(qd, i, h)) - l(q, &bump(qd, i, -h))) / (2.0 * h)
        };
        let tau = m.inverse_dynamics(&q, &qd, &qdd);
        for i in 0..5 {
            // d/dt ∂L/∂q̇_i = Σ_j ∂p_i/∂q_j·q̇_j + ∂p_i/∂q̇_j·q̈_j.
            let mut ddt = 0.0;
            for j in 0..5 {
                ddt +=
                    (p(i, &bump(&q, j, h), &qd) - p(i, &bump(&q, j, -h), &qd)) / (2.0 * h) * qd[j];
                ddt +=
                    (p(i, &q, &bump(&qd, j, h)) - p(i, &q, &bump(&qd, j, -h))) / (2.0 * h) * qdd[j];
            }
            let dl = (l(&bump(&q, i, h), &qd) - l(&bump(&q, i, -h), &qd)) / (2.0 * h);
            let euler_lagrange = ddt - dl;
            assert!(
                (euler_lagrange - tau[i]).abs() < 1e-6 * (1.0 + tau[i].abs()),
                "{variant:?} coordinate {i}: Euler–Lagrange {euler_lagrange} vs equations of motion {}",
                tau[i]
            );
        }
    }
}

/// Largest |motor work − (ΔT + ΔV)| over a run, relative to the largest |ΔT + ΔV|.
fn energy_residual(samples: &[State]) -> f64 {
    let e0 = samples[0].kinetic + samples[0].potential;
    let scale = samples
        .iter()
        .map(|s| (s.kinetic + s.potential - e0).abs())
        .fold(0.0, f64::max);
    samples
        .iter()
        .map(|s| (s.motor_work - (s.kinetic + s.potential - e0)).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn motor_work_equals_the_energy_change_and_the_constraints_hold_over_20_s() {
    let (desc, g) = description();
    // The carriage ramps to 0.3 m at 0.15 m/s while the motor lifts the pendulum:
    // the steering constraint changes under the robot, and still does no work.
    let inputs = inputs(0.3, 0.15, THESIS_LAW);
    for variant in Variant::THESIS {
        let model = Dynamic::new(&desc, g, variant).unwrap();
        let out = drive(&model, &inputs, Pose::default(), 20.0, TIGHT);
        let residual = energy_residual(&out.samples);
        let drift = out
            .samples
            .iter()
            .map(|s| s.constraint_error)
            .fold(0.0, f64::max);
        let last = out.samples.last().unwrap();
        println!(
            "{variant:?}: 20 s, x = {:.4} m, θ = {:.4} rad, energy residual {residual:.1e}, constraint drift {drift:.1e}, {} steps",
            last.x, last.theta, out.stats.steps
        );
        assert!(residual < 1e-8, "{variant:?}: energy residual {residual:e}");
        assert!(drift < 1e-9, "{variant:?}: constraint violation {drift:e}");
        assert!((last.t - 20.0).abs() < 1e-12);
    }
}

#[test]
fn planar_and_full_models_agree_when_d_is_zero() {
    let (desc, g) = description();
    let inputs = inputs(0.0, 0.15, THESIS_LAW);
    let full = drive(
        &Dynamic::new(&desc, g, Variant::Derived).unwrap(),
        &inputs,
        Pose::default(),
        20.0,
        TIGHT,
    );
    let flat = drive(
        &Planar::new(&desc, g, Variant::Derived).unwrap(),
        &inputs,
        Pose::default(),
        20.0,
        TIGHT,
    );
    assert_eq!(full.samples.len(), flat.samples.len());
    let worst = full
        .samples
        .iter()
        .zip(&flat.samples)
        .map(|(a, b)| {
            (a.phi - b.phi)
                .abs()
                .max((a.x - b.x).abs())
                .max((a.alpha - b.alpha).abs())
        })
        .fold(0.0, f64::max);
    println!("d = 0: largest |Δφ|, |Δx|, |Δα| over 20 s: {worst:.1e}");
    assert!(worst < 1e-9, "planar and full differ by {worst:e}");
    assert!(
        full.samples.last().unwrap().x > 0.05,
        "the robot rolls forward"
    );
}

#[test]
fn fig_4_2a_constant_d_traces_the_models_own_circle() {
    let (desc, g) = description();
    // Thesis inputs: d = 0.3 from t = 0, α_d = 0.1·t. 20 s cover 0.14 m; 150 s a third of the circle.
    let inputs = inputs(0.3, f64::INFINITY, THESIS_LAW);
    for variant in Variant::THESIS {
        let model = Dynamic::new(&desc, g, variant).unwrap();
        let out = drive(&model, &inputs, Pose::default(), 150.0, DEFAULT_STEPPING);
        let points: Vec<(f64, f64)> = out.samples.iter().map(|s| (s.x, s.y)).collect();
        let (cx, cy, radius) = fit_circle(&points).unwrap();
        let off = points
            .iter()
            .map(|(x, y)| ((x - cx).hypot(y - cy) - radius).abs())
            .fold(0.0, f64::max);
        let stated = model.robot.steering.turning_radius(0.3).abs();
        let rolled = (model.robot.steering.speed(0.3).value
            / model.robot.steering.heading_rate(0.3).value)
            .abs();
        println!(
            "Fig. 4.2a {variant:?}: fitted R = {radius:.5} m (points off it by ≤ {off:.1e} m), the model's R = {stated:.5} m, ρ/κ = {rolled:.5} m",
        );
        assert!(
            (radius - rolled).abs() / rolled < 1e-6,
            "{variant:?}: the path is the circle ρ/κ"
        );
        match variant {
            Variant::Derived => assert!((radius - stated).abs() / stated < 1e-6),
            // As printed, R = (ls/2)·c2/(c1·d) is not the circle θ̇ = c1·d·φ̇ drives.
            Variant::AsPrinted => assert!((stated / radius - desc.ls / 2.0).abs() < 1e-5),
            Variant::Calibrated => unreachable!("not among the thesis' variants"),
        }
    }
}

#[test]
fn fig_4_2b_d_zero_from_45_degrees_is_a_straight_line_at_45_degrees() {
    let (desc, g) = description();
    let inputs = inputs(0.0, 0.15, THESIS_LAW);
    let start = Pose {
        theta: std::f64::consts::FRAC_PI_4,
        ..Pose::default()
    };
    for variant in Variant::THESIS {
        let model = Dynamic::new(&desc, g, variant).unwrap();
        let out = drive(&model, &inputs, start, 20.0, DEFAULT_STEPPING);
        let last = out.samples.last().unwrap();
        let off_line = out
            .samples
            .iter()
            .map(|s| (s.y - s.x).abs())
            .fold(0.0, f64::max);
        println!(
            "Fig. 4.2b {variant:?}: ends at ({:.4}, {:.4}), off the 45° line by {off_line:.1e}",
            last.x, last.y
        );
        assert!(off_line < 1e-12 * (1.0 + last.x.abs()));
        assert!((last.theta - start.theta).abs() < 1e-12);
        // As printed the robot rolls backwards: "φ is negative".
        match variant {
            Variant::Derived => assert!(last.x > 0.05),
            Variant::AsPrinted => assert!(last.x < -0.05),
            Variant::Calibrated => unreachable!("not among the thesis' variants"),
        }
    }
}

/// The planar model's state after `t_end` s, integrated as asked.
fn planar_end(model: &Planar, inputs: &Inputs, t_end: f64, stepping: Stepping) -> [f64; planar::N] {
    let y0 = model.initial(Pose::default(), 0.0);
    let carriage = (0.0, 0.0);
    integrate(
        |t, y| model.rhs(t, y, carriage, inputs),
        0.0,
        y0,
        t_end,
        stepping,
        |_| Flow::Continue,
    )
    .unwrap()
    .y
}

#[test]
fn dormand_prince_converges_at_order_5_and_follows_its_tolerance() {
    let (desc, g) = description();
    let model = Planar::new(&desc, g, Variant::Derived).unwrap();
    // (At h ≥ 0.02 s the rocking is not yet resolved and the ratio is below 2⁵.)
    // A non-stiff drive (the computed-torque law scales its gains by J) keeps fixed steps stable.
    let inputs = inputs(0.0, 0.15, MotorLaw::ComputedTorque { w: 5.0 });
    let reference = planar_end(&model, &inputs, 2.0, Stepping::Fixed { h: 1e-4 });
    let error = |y: [f64; planar::N]| (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs());
    let errors: Vec<f64> = [0.01, 0.005, 0.0025]
        .iter()
        .map(|&h| error(planar_end(&model, &inputs, 2.0, Stepping::Fixed { h })))
        .collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        println!(
            "fixed step halved: error {:.2e} → {:.2e}, order {order:.2}",
            pair[0], pair[1]
        );
        assert!((4.6..5.4).contains(&order), "observed order {order}");
    }
    let mut last = f64::INFINITY;
    for rtol in [1e-5, 1e-7, 1e-9] {
        let e = error(planar_end(
            &model,
            &inputs,
            2.0,
            Stepping::Adaptive {
                rtol,
                atol: rtol * 1e-3,
            },
        ));
        println!("rtol {rtol:e}: error {e:.2e}");
        assert!(e < 100.0 * rtol, "error {e} at rtol {rtol}");
        assert!(
            e < last / 10.0,
            "tightening 100× cut the error only from {last} to {e}"
        );
        last = e;
    }
}

struct PlanarSystem<'a> {
    model: &'a Planar,
    inputs: &'a Inputs,
}

impl ode_solvers::System<f64, ode_solvers::SVector<f64, { planar::N }>> for PlanarSystem<'_> {
    fn system(
        &self,
        t: f64,
        y: &ode_solvers::SVector<f64, { planar::N }>,
        dy: &mut ode_solvers::SVector<f64, { planar::N }>,
    ) {
        let y: [f64; planar::N] = std::array::from_fn(|i| y[i]);
        let f = self.model.rhs(t, &y, (0.0, 0.0), self.inputs);
        for i in 0..planar::N {
            dy[i] = f[i];
        }
    }
}

#[test]
fn dormand_prince_agrees_with_the_ode_solvers_crate() {
    let (desc, g) = description();
    let model = Planar::new(&desc, g, Variant::Derived).unwrap();
    let inputs = inputs(0.0, 0.15, MotorLaw::ComputedTorque { w: 5.0 });
    let y0 = ode_solvers::SVector::<f64, { planar::N }>::from_column_slice(
        &model.initial(Pose::default(), 0.0),
    );
    let mut theirs = ode_solvers::Dopri5::new(
        PlanarSystem {
            model: &model,
            inputs: &inputs,
        },
        0.0,
        10.0,
        1.0,
        y0,
        1e-11,
        1e-13,
    );
    theirs.integrate().unwrap();
    // ode_solvers 0.6.2's output at t_end itself came out wrong here (φ = −9.6
    // where every other output agrees to 1e-12), so compare at the interior outputs.
    for (t, y) in theirs.x_out().iter().zip(theirs.y_out()).skip(1).take(8) {
        let ours = planar_end(
            &model,
            &inputs,
            *t,
            Stepping::Adaptive {
                rtol: 1e-11,
                atol: 1e-13,
            },
        );
        for i in 0..planar::N {
            assert!(
                (ours[i] - y[i]).abs() < 1e-8 * (1.0 + y[i].abs()),
                "t = {t}, component {i}: ours {} vs ode_solvers {}",
                ours[i],
                y[i]
            );
        }
    }
}
