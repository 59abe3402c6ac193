//! The robot as a rimless wheel on a slope against the closed forms
//! ([`monodrive::rimless`]): at d = 0, the pendulum's centre of mass on the
//! axis and turning freely, and stiff springs, its landings keep η of the
//! rate and it settles on the rigid wheel's steady gait.

use monodrive::control::MotorLaw;
use monodrive::multibody::Settings;
use monodrive::params::Params;
use monodrive::rimless::{landings, RimlessWheel, Step, LANDING_GAP, LANDING_WINDOW};
use monodrive::robot::Robot;
use monodrive::run::{simulate, SimRequest};

/// The landings of the robot's walk down `slope` from 3 rad/s, motor off,
/// over `duration` at time step `dt`, sampled every millisecond, and its
/// mean speed over the second half.
fn walk(robot: &Robot, slope: f64, dt: f64, duration: f64) -> (Vec<Step>, f64) {
    let request = SimRequest {
        duration,
        alpha_rate: 0.0,
        law: MotorLaw::Free,
        settings: Settings {
            slope,
            start_rate: 3.0,
            ..Settings::with_steps(dt, 2, None)
        },
        sample_every: (1e-3 / dt).round() as usize,
        ..SimRequest::default()
    };
    let samples = simulate(robot, &request).unwrap().samples;
    let (half, end) = (&samples[samples.len() / 2], samples.last().unwrap());
    let speed = (end.x - half.x) / (end.t - half.t);
    let phi: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, s.phi)).collect();
    (
        landings(&phi, robot.description.feet, LANDING_GAP, LANDING_WINDOW),
        speed,
    )
}

fn mean(steps: &[Step], f: impl Fn(&Step) -> f64) -> f64 {
    steps.iter().map(f).sum::<f64>() / steps.len() as f64
}

#[test]
fn the_stiff_robot_lands_and_walks_as_the_rigid_rimless_wheel() {
    let params = Params {
        k: 1e5,
        foot_damping: 900.0,
        lp: 1e-6,
        ..Params::default()
    };
    let robot = Robot::new(&params).unwrap();
    let slope = 0.05;
    let wheel = RimlessWheel::of_robot(&robot.description, params.g, slope);
    let (steps, speed) = walk(&robot, slope, 2.5e-4, 6.0);
    assert!(steps.len() > 40, "{} landings", steps.len());
    let late = &steps[steps.len() / 2..];
    let eta = mean(late, |s| s.after / s.before);
    let before = mean(late, |s| s.before);
    let expected_speed = wheel.steady_speed().unwrap();
    // Measured: η 0.3 %, ω⁻ 0.1 %, the speed 0.2 % off.
    assert!(
        (eta / wheel.eta() - 1.0).abs() < 0.01,
        "η {eta} against {}",
        wheel.eta()
    );
    assert!(
        (before / wheel.steady_before() - 1.0).abs() < 0.02,
        "ω⁻ {before} against {}",
        wheel.steady_before()
    );
    assert!(
        (speed / expected_speed - 1.0).abs() < 0.02,
        "speed {speed} against {expected_speed}"
    );
}

#[test]
fn the_rimless_wheels_steady_gait_lifts_off_from_a_slope_of_0_176() {
    // Where McGeer's closed forms stop holding for the stiff robot: past
    // the slope where the steady ω⁻ makes the stance spoke pull. (The
    // multibody, on springs, flies earlier: from 0.15 its wheels are off the
    // ground 24 % of the time; docs/convergence.md.)
    let stiff = Params {
        k: 1.0e5,
        lp: 1.0e-6,
        ..Params::default()
    };
    let robot = Robot::new(&stiff).unwrap();
    let wheel = |s: f64| RimlessWheel::of_robot(&robot.description, robot.g, s);
    let (mut lo, mut hi) = (0.01, 0.5);
    assert!(!wheel(lo).steady_lifts_off() && wheel(hi).steady_lifts_off());
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if wheel(mid).steady_lifts_off() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // Held by the direct integration, not the closed form: the stance
    // spoke's push per unit mass at the end of the last vault of a long walk,
    // g·cos(π/N + s) − ω⁻²·l, with the integrated ω⁻, changes sign across
    // the same slope (and there, at 0.176 rad, lies the finding quoted in
    // docs/convergence.md).
    let push_at_landing = |s: f64| {
        let w = wheel(s);
        let steps = w.integrate(1.5, 400, 1e-4);
        let before = steps.last().unwrap().before;
        let half_pitch = std::f64::consts::PI / f64::from(w.spokes);
        w.g * (half_pitch + s).cos() - before * before * w.length
    };
    assert!(
        push_at_landing(hi - 0.002) > 0.0,
        "still pushing below {hi}"
    );
    assert!(push_at_landing(hi + 0.002) < 0.0, "pulling above {hi}");
    assert!((0.17..0.18).contains(&hi), "lifts off from {hi}");
}
