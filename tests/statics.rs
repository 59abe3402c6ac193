//! Hooke's law and static balance of the multibody robot (issue 2): the
//! wheels' radii at rest against eq. 3.1–3.5, the loads against the weight.

use monodrive::control::{AlphaProfile, CarriagePlan, MotorLaw};
use monodrive::kinetostatic::{Kinetostatic, Stance};
use monodrive::multibody::{Inputs, MultibodySim, Settings};
use monodrive::params::Params;
use monodrive::robot::generate_urdf;
use monodrive::state::State;

/// Holds the carriage at `d` (pendulum hanging, motor holding α = 0) and
/// returns the state averaged over the last 0.5 s, once the carriage has settled.
fn rest(d: f64, friction: f64) -> (State, MultibodySim) {
    let params = Params {
        friction,
        ..Params::default()
    };
    let inputs = Inputs {
        alpha: AlphaProfile::Constant { value: 0.0 },
        law: MotorLaw::Thesis { w: 10.0 },
        carriage: CarriagePlan::hold(d, params.d_dot),
    };
    let mut sim = MultibodySim::new(
        &generate_urdf(&params),
        "<generated>",
        Settings::default(),
        inputs,
    )
    .unwrap();
    let settle = CarriagePlan::hold(d, params.d_dot).settled_at() + 1.0;
    let mut samples = Vec::new();
    sim.run(settle + 0.5, 10, |s| {
        if s.t > settle {
            samples.push(*s)
        }
    })
    .unwrap();
    let n = samples.len() as f64;
    let mut mean = State::default();
    for s in &samples {
        mean.r1 += s.r1 / n;
        mean.r2 += s.r2 / n;
        mean.q1 += s.q1 / n;
        mean.q2 += s.q2 / n;
        mean.load1 += s.load1 / n;
        mean.load2 += s.load2 / n;
        mean.coupling_error = mean.coupling_error.max(s.coupling_error);
        mean.contacts1 = s.contacts1;
        mean.contacts2 = s.contacts2;
        mean.d += s.d / n;
    }
    (mean, sim)
}

#[test]
fn hooke_at_rest_with_the_carriage_centred() {
    let p = Params::default();
    let (s, _) = rest(0.0, p.friction);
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
        s.coupling_error < 1e-4,
        "coupling error at rest {}",
        s.coupling_error
    );
    assert_eq!(
        (s.contacts1, s.contacts2),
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
    let (_, sim) = rest(0.0, 0.0);
    let model = Kinetostatic::from_description(&sim.description, p.g);
    let stance = Stance::TwoFeet {
        feet: p.feet,
        foot_radius: p.foot_radius,
    };
    let mut rows = Vec::new();
    for d in [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3] {
        let (s, _) = rest(d, 0.0);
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
