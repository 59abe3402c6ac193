//! Closed-loop tracking (`monodrive::tracking`): the path's geometry, and the
//! loop closed on the reduced planar model, which open loop cannot correct.

use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, THESIS_DRIVE};
use monodrive::motion::{Command, Pose};
use monodrive::params::Params;
use monodrive::reduced::kinetostatic::Kinetostatic;
use monodrive::reduced::planar::Planar;
use monodrive::reduced::run::{run, Drive, DEFAULT_STEPPING};
use monodrive::reduced::steering::Steering;
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, Description};
use monodrive::tracking::{Path, Tracker, DEFAULT_LAMBDA};
use std::f64::consts::FRAC_PI_8;

const COMMANDS: [Command; 3] = [
    Command::Turn { angle: FRAC_PI_8 },
    Command::Straight { length: 0.5 },
    Command::Turn { angle: -FRAC_PI_8 },
];

#[test]
fn the_path_of_a_turn_and_a_straight_ends_where_geometry_says() {
    let (a, r, l) = (FRAC_PI_8, 0.6, 0.5);
    let end = Path::of_commands(Pose::default(), &COMMANDS[..2], r)
        .end()
        .unwrap();
    // An arc of angle A on radius R, then L along the new heading.
    let (x, y) = (r * a.sin() + l * a.cos(), r * (1.0 - a.cos()) + l * a.sin());
    assert!(
        (end.x - x).abs() < 1e-12 && (end.y - y).abs() < 1e-12,
        "{end:?}"
    );
    assert!((end.theta - a).abs() < 1e-12);
    // The S-curve ends level, shifted by 2·R·(1 − cos A) + L·sin A.
    let end = Path::of_commands(Pose::default(), &COMMANDS, r)
        .end()
        .unwrap();
    assert!(end.theta.abs() < 1e-12);
    assert!((end.y - (2.0 * r * (1.0 - a.cos()) + l * a.sin())).abs() < 1e-12);
}

/// The planar `derived` model from `start` to the end of [`COMMANDS`]' path
/// on derived's own radius: closed loop (tracking it) or open loop (its own
/// plan from the origin's commands). Returns (end pose, goal).
fn drive_from(start: Pose, closed: bool) -> (Pose, Pose) {
    let p = Params::default();
    let desc = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    let kin = Kinetostatic::from_description(&desc, p.g);
    let steering = Steering::new(&kin, Variant::Derived).unwrap();
    let radius = steering.turning_radius(desc.carriage_travel).abs();
    let path = Path::of_commands(Pose::default(), &COMMANDS, radius);
    let goal = path.end().unwrap();
    let model = Planar::new(&desc, p.g, Variant::Derived).unwrap();
    let inputs = Inputs {
        alpha: AlphaProfile::Ramp {
            rate: 0.1,
            start: 0.0,
        },
        law: THESIS_DRIVE.law,
        carriage: CarriagePlan::hold(0.0, desc.d_dot),
    };
    let tracker = Tracker::new(path, steering, desc.carriage_travel, DEFAULT_LAMBDA);
    let drive = Drive {
        inputs: &inputs,
        commands: if closed { &[] } else { &COMMANDS },
        d_max: desc.carriage_travel,
        start,
        duration: 400.0,
        sample_every: 0.1,
        stepping: DEFAULT_STEPPING,
        tracker: closed.then_some(tracker),
    };
    let out = run(&model, &drive).unwrap();
    assert!(out.commands_done_at.is_some(), "the run reached its end");
    let s = out.samples.last().unwrap();
    let end = Pose {
        x: s.x,
        y: s.y,
        theta: s.theta,
    };
    (end, goal)
}

fn miss(end: Pose, goal: Pose) -> (f64, f64) {
    (
        (end.x - goal.x).hypot(end.y - goal.y),
        (end.theta - goal.theta).abs(),
    )
}

#[test]
fn closed_loop_reaches_the_goal_from_a_start_that_open_loop_carries_along() {
    // Started 5 cm to the left of the path and turned 0.1 rad off it.
    let start = Pose {
        x: 0.0,
        y: 0.05,
        theta: 0.1,
    };
    let (open, goal) = drive_from(start, false);
    let (closed, _) = drive_from(start, true);
    let (open_miss, open_heading) = miss(open, goal);
    let (closed_miss, closed_heading) = miss(closed, goal);
    println!("open loop: {open_miss:.4} m, {open_heading:.4} rad; closed: {closed_miss:.4} m, {closed_heading:.4} rad");
    // Open loop keeps the offset: it ends turned by about the start's 0.1 rad
    // and further off than it started.
    assert!(open_heading > 0.08, "{open_heading}");
    assert!(open_miss > 0.05, "{open_miss}");
    // Closed loop takes it out over 1/λ = 0.2 m of path, well within the 1 m,
    // to a tenth of that (what is left is the lag behind the last turn).
    assert!(closed_miss < 0.01, "{closed_miss}");
    assert!(closed_heading < 0.03, "{closed_heading}");
    // From the path's own start, it ends on the goal.
    let (on_path, _) = drive_from(Pose::default(), true);
    let (m, h) = miss(on_path, goal);
    assert!(m < 0.01 && h < 0.03, "{m} m, {h} rad");
}

#[test]
fn retargeting_the_carriage_keeps_d_from_then_on() {
    let mut plan = CarriagePlan {
        targets: vec![(0.0, 0.3), (3.0, -0.15)],
        d_dot: 0.15,
    };
    let reference = plan.clone();
    plan.retarget(3.5, 0.1);
    assert_eq!(plan.targets.len(), 2, "the history is compacted");
    // At 3.5 s the carriage is on its way from 0.3 to −0.15, at 0.225; it
    // is there still, and from there heads down for 0.1 at d_dot.
    assert!((plan.eval(3.5).0 - reference.eval(3.5).0).abs() < 1e-15);
    assert!((plan.eval(3.5).0 - 0.225).abs() < 1e-12);
    let (d, rate) = plan.eval(4.0);
    assert!((d - 0.15).abs() < 1e-12, "{d}");
    assert!((rate + 0.15).abs() < 1e-12, "{rate}");
    assert!((plan.eval(10.0).0 - 0.1).abs() < 1e-12);
}
