//! `monodrive calibrate`: the radii fitted to the multibody give the
//! turning radius the multibody drives, which derived's do not.

use monodrive::calibrate::{calibrate, Plan};
use monodrive::params::Params;
use monodrive::robot::Robot;
use monodrive::run::{simulate, SimRequest};

#[test]
fn the_calibrated_r_min_is_the_radius_the_multibody_turns_on_at_full_travel() {
    let p = Params::default();
    let robot = Robot::new(&p).unwrap();
    let travel = robot.description.carriage_travel;
    let plan = Plan {
        rates: vec![1.0],
        phases: 2,
        ..Plan::default_for(travel)
    };
    let c = calibrate(&robot, &plan).unwrap();
    let fit = c.fits[0];
    // An independent run: 20 s at full travel, the circle fitted to its path.
    let request = SimRequest {
        duration: 20.0,
        d: travel,
        alpha_rate: 1.0,
        ..SimRequest::default()
    };
    let run = simulate(&robot, &request).unwrap();
    let driven = run.summary.turning_radius.unwrap();
    let off = |r: f64| (r / driven - 1.0).abs();
    println!(
        "R_min: calibrated {:.4} ± {:.1e} m, derived {:.4} m; the multibody turns on {driven:.4} m",
        fit.r_min.value, fit.r_min.standard_error, c.derived.2
    );
    assert!(
        off(fit.r_min.value) < 0.02,
        "calibrated {} against {driven}",
        fit.r_min.value
    );
    // derived's kinetostatic radii plan a tighter turn than the robot drives.
    assert!(
        off(c.derived.2) > 0.05,
        "derived {} against {driven}",
        c.derived.2
    );
    // The start phases agree to well under the 2 %.
    assert!(fit.r_min.standard_error < 0.005 * fit.r_min.value);
    // Each run's κ is the fitted cone's to twice the phases' own spread (2.6 %
    // at d = 0.1, the shortest turn): the radii are linear in d.
    for point in &c.points {
        let (r1, r2) = (
            fit.c2.value - fit.c1.value * point.d,
            fit.c2.value + fit.c1.value * point.d,
        );
        let tan_beta = (r2 - r1) / robot.description.ls;
        let kappa = tan_beta / (1.0 + tan_beta * tan_beta).sqrt();
        assert!(
            (point.kappa / kappa - 1.0).abs() < 0.05,
            "{point:?}: κ {kappa}"
        );
    }
}
