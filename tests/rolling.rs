//! Rolling and steering of the multibody robot under the thesis' inputs (issue 2).

use monodrive::multibody::{simulate, SimRequest};
use monodrive::params::Params;
use monodrive::robot::Robot;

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
