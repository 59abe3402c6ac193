//! The inputs shared by both models: α_d profiles, torque laws and the
//! rate-limited carriage command (thesis 4.1 step 7, 5.2.1).

use monodrive::control::{AlphaProfile, CarriagePlan, MotorLaw, Pendulum};

#[test]
fn carriage_moves_at_d_dot_and_stops_on_target() {
    // From 0 to 0.3 at 0.15 m/s: 2 s, then hold.
    let plan = CarriagePlan::hold(0.3, 0.15);
    let (d, rate) = plan.eval(1.0);
    assert!((d - 0.15).abs() < 1e-12 && rate == 0.15, "{d} {rate}");
    assert_eq!(plan.eval(2.5), (0.3, 0.0));
    assert!((plan.settled_at() - 2.0).abs() < 1e-12);
    // A second target at t = 3 s: back to −0.15 takes 3 s, half-way at t = 4.5 s.
    let plan = CarriagePlan {
        targets: vec![(0.0, 0.3), (3.0, -0.15)],
        d_dot: 0.15,
    };
    let (d, rate) = plan.eval(4.5);
    assert!((d - 0.075).abs() < 1e-12 && rate == -0.15, "{d} {rate}");
    assert!((plan.settled_at() - 6.0).abs() < 1e-12);
    // A target that interrupts a move: at t = 1 s the carriage is at 0.15, back at 0 by 2 s.
    let plan = CarriagePlan {
        targets: vec![(0.0, 0.3), (1.0, 0.0)],
        d_dot: 0.15,
    };
    assert!(
        (plan.settled_at() - 2.0).abs() < 1e-12,
        "{}",
        plan.settled_at()
    );
    assert!(plan.eval(2.5).0.abs() < 1e-12);
}

#[test]
fn alpha_profiles_give_value_and_rate() {
    let ramp = AlphaProfile::Ramp {
        rate: 0.1,
        start: 2.0,
    };
    assert_eq!(ramp.eval(1.0), (0.0, 0.0, 0.0));
    let (a, ad, _) = ramp.eval(12.0);
    assert!((a - 1.0).abs() < 1e-12 && ad == 0.1);
    let steps = AlphaProfile::Piecewise {
        points: vec![(0.0, 0.0), (1.0, 0.5), (3.0, 0.5)],
    };
    assert_eq!(steps.eval(0.5), (0.25, 0.5, 0.0));
    assert_eq!(steps.eval(2.0), (0.5, 0.0, 0.0));
    assert_eq!(steps.eval(9.0), (0.5, 0.0, 0.0));
}

#[test]
fn torque_laws_as_servo_gains() {
    let pendulum = Pendulum {
        inertia: 0.01,
        gravity_torque: 1.3734,
    };
    // Thesis: τ = α̈_d + 2w(α̇_d − α̇) + w²(α_d − α), per unit inertia.
    let thesis = MotorLaw::Thesis { w: 10.0 }.gains((1.0, 0.1, 0.5), 0.3, &pendulum);
    let tau = thesis.torque(0.9, 0.0);
    assert!(
        (tau - (0.5 + 20.0 * 0.1 + 100.0 * 0.1)).abs() < 1e-12,
        "{tau}"
    );
    // Computed torque: J(α̈_d + 2w ė + w² e) + M2·g·lp·sin γ.
    let ct = MotorLaw::ComputedTorque { w: 10.0 }.gains((1.0, 0.1, 0.5), 0.3, &pendulum);
    let tau = ct.torque(0.9, 0.0);
    let expected = 0.01 * (0.5 + 2.0 + 10.0) + 1.3734 * 0.3f64.sin();
    assert!((tau - expected).abs() < 1e-12, "{tau} vs {expected}");
}
