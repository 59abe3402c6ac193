//! The multibody's mechanism indicators against physics: the loads at rest
//! are the statics' shares, on a slope below atan μ the robot stands and
//! above it slides at Coulomb's rate, and the bounce ratio is N·|φ̇|/√(2k/M).

use monodrive::multibody::{Indicators, Settings};
use monodrive::params::Params;
use monodrive::reduced::kinetostatic::{Kinetostatic, Stance};
use monodrive::robot::Robot;
use monodrive::run::{simulate, SimRequest};
use monodrive::state::State;

/// The robot standing still (no drive) at carriage position `d` for `duration`
/// on ground of slope `slope`, sampled every 10 steps.
fn standing(params: &Params, d: f64, slope: f64, duration: f64) -> Vec<State> {
    let robot = Robot::new(params).unwrap();
    let request = SimRequest {
        duration,
        d,
        alpha_rate: 0.0,
        settings: Settings {
            slope,
            ..Settings::statics()
        },
        ..SimRequest::default()
    };
    simulate(&robot, &request).unwrap().samples
}

fn mean(samples: &[State], f: impl Fn(&State) -> f64) -> f64 {
    samples.iter().map(f).sum::<f64>() / samples.len() as f64
}

#[test]
fn the_loads_at_rest_are_the_statics_shares_to_1_percent() {
    let params = Params::default();
    let robot = Robot::new(&params).unwrap();
    let k = Kinetostatic::from_description(&robot.description, params.g);
    for d in [0.0, 0.15, 0.3] {
        let samples = standing(&params, d, 0.0, 1.0);
        let last = &samples[samples.len() - 50..];
        let stance = Stance::TwoFeet {
            feet: params.feet,
            foot_radius: params.foot_radius,
        };
        let statics = k.solve(d, 0.0, stance).unwrap();
        let (l1, l2) = (mean(last, |s| s.load1), mean(last, |s| s.load2));
        for (measured, expected) in [(l1, statics.load1), (l2, statics.load2)] {
            assert!(
                (measured / expected - 1.0).abs() < 0.01,
                "d = {d}: load {measured:.3} N against the statics' {expected:.3} N"
            );
        }
        // Standing still, both wheels are on the ground and do not bounce.
        let i = Indicators::of(last, 0.0, &robot.description, params.g).unwrap();
        assert_eq!(i.airborne, 0.0);
        assert!(i.landing < 1e-3 && i.lateral < 1e-6, "{i:?}");
    }
}

#[test]
fn on_a_slope_below_atan_mu_the_robot_stands_and_above_it_slides_at_coulombs_rate() {
    // μ = 0.05: atan μ = 2.9°. The stance on two feet at ±π/16 (11.25°) keeps
    // the robot from rolling over a foot on either slope, so only friction
    // decides: it holds on 2°, and on 6° the robot slides downhill (+x) at
    // a = g·(sin s − μ·cos s).
    let params = Params {
        friction: 0.05,
        ..Params::default()
    };
    let x_at = |samples: &[State], t: f64| samples.iter().find(|s| s.t >= t).map(|s| s.x).unwrap();
    let gentle = standing(&params, 0.0, 2f64.to_radians(), 1.0);
    let end = gentle.last().unwrap().t;
    let crept = (x_at(&gentle, end) - x_at(&gentle, end - 0.5)).abs();
    assert!(crept < 1e-4, "2°: crept {crept} m in 0.5 s");
    // Each wheel holds its share of the weight's downhill pull: tan s / μ of its friction.
    let last = &gentle[gentle.len() - 20..];
    // The ground carries the weight's normal component, m·g·cos s.
    let normal = mean(last, |s| s.load1 + s.load2);
    let weight = (params.m1 + params.m2) * params.g * 2f64.to_radians().cos();
    assert!(
        (normal / weight - 1.0).abs() < 0.01,
        "2°: the ground carries {normal:.3} N against m·g·cos s = {weight:.3} N"
    );
    let expected = 2f64.to_radians().tan() / params.friction;
    for (w, grip) in [(1, mean(last, |s| s.grip1)), (2, mean(last, |s| s.grip2))] {
        assert!(
            (grip / expected - 1.0).abs() < 0.02,
            "2°: wheel {w}'s traction use {grip:.4} against tan s / μ = {expected:.4}"
        );
    }

    let s = 6f64.to_radians();
    let steep = standing(&params, 0.0, s, 1.0);
    let end = steep.last().unwrap().t;
    // x(t) over the last 0.6 s: its second difference over 0.3 s steps is a·h².
    let h = 0.3;
    let (x0, x1, x2) = (
        x_at(&steep, end - 2.0 * h),
        x_at(&steep, end - h),
        x_at(&steep, end),
    );
    let accel = (x2 - 2.0 * x1 + x0) / (h * h);
    let expected = params.g * (s.sin() - params.friction * s.cos());
    assert!(
        (accel / expected - 1.0).abs() < 0.1,
        "6°: slides at {accel:.3} m/s² against g·(sin s − μ·cos s) = {expected:.3}"
    );
    let slide = mean(&steep[steep.len() - 20..], |s| s.slip1.min(s.slip2));
    assert!(slide > 0.1, "every foot slides: {slide} m/s");
    // Sliding, both wheels use all the traction Coulomb allows.
    let grip = mean(&steep[steep.len() - 20..], |s| s.grip1.min(s.grip2));
    assert!(grip > 0.99, "6°: traction use {grip:.4} while sliding");
}

#[test]
fn the_bounce_ratio_is_n_phi_dot_over_the_spring_frequency() {
    let params = Params::default();
    let robot = Robot::new(&params).unwrap();
    let run = simulate(
        &robot,
        &SimRequest {
            duration: 4.0,
            alpha_rate: 1.0,
            ..SimRequest::default()
        },
    )
    .unwrap();
    // Per sample, the shaft's spin from Rapier's angular velocity against φ's
    // own rate between samples (its rotation, unwrapped).
    let after: Vec<&State> = run
        .samples
        .iter()
        .filter(|s| s.t > run.drive_start)
        .collect();
    let bounce = (2.0 * params.k / (params.m1 + params.m2)).sqrt();
    let n = f64::from(params.feet);
    let from_phi: f64 = after
        .windows(2)
        .map(|w| n * ((w[1].phi - w[0].phi) / (w[1].t - w[0].t)).abs() / bounce)
        .sum::<f64>()
        / (after.len() - 1) as f64;
    let measured = after.iter().map(|s| s.landing).sum::<f64>() / after.len() as f64;
    assert!(
        (measured / from_phi - 1.0).abs() < 0.05,
        "landing ratio {measured:.3} against N·|Δφ/Δt|/ω = {from_phi:.3}"
    );
}

#[test]
fn a_wheel_loaded_past_its_springs_travel_rests_on_its_stop_where_the_statics_have_no_equilibrium()
{
    // At d = 0.3 m the small wheel carries most of the weight. Hooke's law
    // holds its spring at q2 = r0 − R2/k while R2 < k·(r0 − stop); with M2 = 3.5 kg
    // the statics' equilibrium would need a radius below zero, and the
    // multibody's wheel sits on its stop instead, the stop carrying what the
    // spring cannot. The robot rolls (α_d = 1·t): standing, the two feet's
    // friction holds the radius where it was (they must slide to change it).
    for (m2, on_stop) in [(2.0, false), (3.5, true)] {
        let params = Params {
            m2,
            ..Params::default()
        };
        let robot = Robot::new(&params).unwrap();
        let d = &robot.description;
        let statics = Kinetostatic::from_description(d, params.g).solve(0.3, 0.0, Stance::OneFoot);
        assert_eq!(statics.is_err(), on_stop, "M2 = {m2}: {statics:?}");
        let request = SimRequest {
            duration: 4.0,
            d: 0.3,
            alpha_rate: 1.0,
            ..SimRequest::default()
        };
        let run = simulate(&robot, &request).unwrap();
        let rolling: Vec<State> = run
            .samples
            .iter()
            .filter(|s| s.t >= run.drive_start + 1.0)
            .cloned()
            .collect();
        let i = Indicators::of(&rolling, 0.0, d, params.g).unwrap();
        let q2 = mean(&rolling, |s| s.q2);
        let load2 = mean(&rolling, |s| s.load2);
        if on_stop {
            assert!(i.bottomed > 0.9, "M2 = {m2}: {i:?}");
            assert!(
                (q2 - d.spring_stop).abs() < 2.0 * d.foot_radius,
                "q2 = {q2}"
            );
            let spring_most = d.k * (d.r0 - d.spring_stop);
            assert!(load2 > spring_most, "{load2} N: the stop carries the rest");
        } else {
            assert_eq!(i.bottomed, 0.0, "M2 = {m2}: {i:?}");
            // The spring (length q2) carries the load R2: all of it on one
            // foot, R2·cos(π/N) on two (each foot's share along its slide);
            // the feet's friction along their slides moves it by a few %.
            let spring = d.k * (d.r0 - q2);
            assert!(
                (spring / load2 - 1.0).abs() < 0.05,
                "the spring's {spring} N against the load's {load2} N"
            );
        }
    }
}
