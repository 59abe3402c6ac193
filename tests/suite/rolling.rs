//! Rolling and steering of the multibody robot under the thesis' inputs.

use monodrive::params::Params;
use monodrive::robot::Robot;
use monodrive::run::{simulate, SimRequest};

#[test]
fn rolls_straight_at_the_disk_speed_with_the_carriage_centred() {
    let robot = Robot::new(&Params::default()).unwrap();
    // α_d = 0.1 t, d = 0: about 0.3 m in 40 s.
    let run = simulate(
        &robot,
        &SimRequest {
            duration: 40.0,
            ..SimRequest::default()
        },
    )
    .unwrap();
    let s = &run.summary;
    println!("{}", serde_json::to_string_pretty(s).unwrap());
    assert!(
        s.foot_cycles >= 4,
        "rolled {} whole foot cycles",
        s.foot_cycles
    );
    assert!(s.distance > 0.1, "rolled only {} m", s.distance);
    assert!(run.samples.last().unwrap().x > 0.1, "rolls forward (+x)");
    assert!(
        s.heading_per_metre_deg < 0.5,
        "heading drifts {}°/m",
        s.heading_per_metre_deg
    );
    assert!(
        (s.speed_ratio - 1.0).abs() < 0.03,
        "net speed / (c2·φ̇) = {}",
        s.speed_ratio
    );
    assert!(
        s.max_coupling_error < 1e-3,
        "coupling error while rolling {}",
        s.max_coupling_error
    );
}

#[test]
fn steers_towards_the_smaller_wheel_on_the_cone_radius() {
    let robot = Robot::new(&Params::default()).unwrap();
    // d = 0.2 loads wheel 2 (+y, left): it shrinks and the robot turns left.
    let request = SimRequest {
        duration: 20.0,
        d: 0.2,
        alpha_rate: 0.5,
        ..SimRequest::default()
    };
    let run = simulate(&robot, &request).unwrap();
    let s = &run.summary;
    println!("{}", serde_json::to_string_pretty(s).unwrap());
    assert!(
        s.r2 < s.r1,
        "wheel 2 is the smaller: r1 = {}, r2 = {}",
        s.r1,
        s.r2
    );
    assert!(
        s.heading_change_deg > 10.0,
        "turns left (θ grows): {}°",
        s.heading_change_deg
    );
    let (fit, cone) = (s.turning_radius.unwrap(), s.cone_radius.unwrap());
    assert!(
        (fit - cone).abs() / cone < 0.05,
        "fitted radius {fit} vs (ls/2)(r1+r2)/(r1−r2) = {cone}"
    );
}

/// frames.rs: γ, the pendulum's COM angle from straight down (about −y), is
/// α − φ, the motor angle less the wheels' roll, the angle the reduced models
/// integrate. The multibody measures it from the COM's position, so this holds
/// the two conventions together; while it drives forward the pendulum leads
/// the shaft on average (γ > 0), its weight's torque rolling the wheels.
#[test]
fn the_pendulum_angle_it_senses_is_the_motor_angle_less_the_roll() {
    let robot = Robot::new(&Params::default()).unwrap();
    let request = SimRequest {
        duration: 3.0,
        d: 0.0,
        alpha_rate: 1.0,
        ..SimRequest::default()
    };
    let run = simulate(&robot, &request).unwrap();
    // The frame's COM sits on the frame's axis below the shaft, so the identity is exact
    // up to the shaft's tilt (none at d = 0).
    for s in &run.samples {
        assert!(
            (s.gamma - (s.alpha - s.phi)).abs() < 1e-6,
            "t = {}: γ {} against α − φ {}",
            s.t,
            s.gamma,
            s.alpha - s.phi
        );
    }
    let driving: Vec<_> = run
        .samples
        .iter()
        .filter(|s| s.t > run.drive_start + 0.2)
        .collect();
    let mean = driving.iter().map(|s| s.gamma).sum::<f64>() / driving.len() as f64;
    assert!(mean > 0.05, "mean γ {mean} rad while driving forward");
}
