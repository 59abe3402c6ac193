//! Thesis ch. 5: Dubins plans executed through the carriage, perfect (steps)
//! and real (d_dot ramps), on the reduced models.

use monodrive::control::THESIS_DRIVE;
use monodrive::motion::Command;
use monodrive::motion::Pose;
use monodrive::params::Params;
use monodrive::planning::dubins::shortest;
use monodrive::planning::{carriage_profile, Profile, Transitions};
use monodrive::reduced::steering::Steering;
use monodrive::reduced::{ReducedRobot, Variant};
use monodrive::robot::{generate_urdf, Description};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, FRAC_PI_8, PI};

fn description() -> (Description, f64) {
    let p = Params::default();
    (
        Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap(),
        p.g,
    )
}

/// Runs `commands` from the origin on the planar model of `variant`, with the
/// thesis' α_d = 0.1·t and motor law; they must finish.
fn execute(
    desc: &Description,
    g: f64,
    variant: Variant,
    commands: &[Command],
    transitions: Transitions,
) -> Profile {
    let out = carriage_profile(
        desc,
        g,
        Pose::default(),
        commands,
        transitions,
        variant,
        (&THESIS_DRIVE.alpha, THESIS_DRIVE.law),
        20_000.0,
    )
    .unwrap();
    assert!(out.finished_at.is_some(), "the commands did not finish");
    out
}

fn steering(desc: &Description, g: f64, variant: Variant) -> Steering {
    ReducedRobot::new(desc, g, variant).unwrap().steering
}

/// The pose after arcs of signed curvature k (0: straight) and length ℓ.
fn along(mut p: Pose, segments: &[(f64, f64)]) -> Pose {
    for &(k, l) in segments {
        if k == 0.0 {
            p.x += l * p.theta.cos();
            p.y += l * p.theta.sin();
        } else {
            let theta = p.theta + k * l;
            p.x += (theta.sin() - p.theta.sin()) / k;
            p.y -= (theta.cos() - p.theta.cos()) / k;
            p.theta = theta;
        }
    }
    p
}

#[test]
fn fig_5_2_perfect_dubins_curve_ends_level_on_the_planned_arcs() {
    let (desc, g) = description();
    let commands = [
        Command::Turn { angle: FRAC_PI_4 },
        Command::Straight { length: 1.0 },
        Command::Turn { angle: -FRAC_PI_4 },
    ];
    let out = execute(&desc, g, Variant::Derived, &commands, Transitions::Perfect);
    let end = out.end;
    let r = steering(&desc, g, Variant::Derived).turning_radius(desc.carriage_travel);
    let expected = along(
        Pose::default(),
        &[
            (1.0 / r, FRAC_PI_4 * r),
            (0.0, 1.0),
            (-1.0 / r, FRAC_PI_4 * r),
        ],
    );
    println!(
        "Fig. 5.2: ends at ({:.5}, {:.5}), θ = {:.1e} after {:.1} s; arcs of R = {r:.4} m predict ({:.5}, {:.5})",
        end.x,
        end.y,
        end.theta,
        out.finished_at.unwrap(),
        expected.x,
        expected.y
    );
    assert!(end.theta.abs() < 1e-9, "final θ {}", end.theta);
    assert!((end.x - expected.x).abs() < 1e-6 && (end.y - expected.y).abs() < 1e-6);
}

#[test]
fn a_dubins_plan_driven_through_perfect_steps_reaches_its_goal() {
    let (desc, g) = description();
    let radius = steering(&desc, g, Variant::Derived).turning_radius(desc.carriage_travel);
    let goal = Pose {
        x: 1.2,
        y: -0.8,
        theta: FRAC_PI_2,
    };
    let plan = shortest(Pose::default(), goal, radius).unwrap();
    let end = execute(
        &desc,
        g,
        Variant::Derived,
        &plan.commands,
        Transitions::Perfect,
    )
    .end;
    println!(
        "{} of {:.4} m: ends at ({:.5}, {:.5}, {:.5})",
        plan.word, plan.length, end.x, end.y, end.theta
    );
    assert!(
        (end.x - goal.x).abs() < 1e-6 && (end.y - goal.y).abs() < 1e-6,
        "end {end:?}"
    );
    let turned = (end.theta - goal.theta).rem_euclid(2.0 * PI);
    assert!(turned.min(2.0 * PI - turned) < 1e-9);
}

#[test]
fn section_5_2_3_real_against_perfect_dubins_curves() {
    let (desc, g) = description();
    let turn = |angle| Command::Turn { angle };
    let straight = |length| Command::Straight { length };
    // The five command sets and the thesis' reported (x, y) differences in %.
    let sets = [
        (
            "5.5",
            vec![turn(FRAC_PI_8), straight(0.5), turn(-FRAC_PI_8)],
            (1.5, 5.0),
        ),
        (
            "5.7",
            vec![turn(FRAC_PI_8), straight(1.5), turn(-FRAC_PI_8)],
            (1.7, 5.0),
        ),
        (
            "5.9",
            vec![turn(FRAC_PI_4), straight(0.5), turn(-FRAC_PI_4)],
            (1.0, 2.0),
        ),
        (
            "5.11",
            vec![turn(FRAC_PI_2), turn(-FRAC_PI_2), turn(FRAC_PI_2)],
            (5.5, 5.5),
        ),
        (
            "5.13",
            vec![turn(FRAC_PI_2), turn(-PI), turn(PI)],
            (0.0, 33.0),
        ),
    ];
    println!("| Fig. | variant | perfect end (x, y) [m] | real end (x, y, θ) | Δx % | Δy % | thesis Δx %, Δy % |");
    println!("|---|---|---|---|---|---|---|");
    for variant in Variant::THESIS {
        // The heading a turn's ramp-down adds after the turn has ended: over
        // T = d_max/d_dot the carriage sweeps [0, d_max] evenly, so
        // Δθ = φ̇·T·⟨κ⟩ with ⟨κ⟩ the mean of κ(d) over [0, d_max] and φ̇ ≈ α̇_d = 0.1 rad/s
        // (the thesis law holds α to α_d; γ is steady between transients).
        let s = steering(&desc, g, variant);
        let d_max = desc.carriage_travel;
        let mean_kappa = (0..1000)
            .map(|i| s.heading_rate((f64::from(i) + 0.5) / 1000.0 * d_max).value)
            .sum::<f64>()
            / 1000.0;
        let ramp_turn = 0.1 * d_max / desc.d_dot * mean_kappa;
        for (figure, commands, thesis) in &sets {
            let perfect = execute(&desc, g, variant, commands, Transitions::Perfect).end;
            let real = execute(&desc, g, variant, commands, Transitions::Real).end;
            let dx = 100.0 * (real.x - perfect.x).abs() / perfect.x.abs();
            let dy = 100.0 * (real.y - perfect.y).abs() / perfect.y.abs();
            println!(
                "| {figure} | {} | ({:.4}, {:.4}) | ({:.4}, {:.4}, {:.4}) | {dx:.2} | {dy:.2} | {}, {} |",
                variant.as_str(),
                perfect.x,
                perfect.y,
                real.x,
                real.y,
                real.theta,
                thesis.0,
                thesis.1
            );
            // Perfect steps end with θ = the sum of the turns. Real ramps keep turning
            // after a turn has ended: into the next turn, which counts it, or into a
            // straight, which does not — then θ ends off.
            let total: f64 = commands
                .iter()
                .map(|c| {
                    if let Command::Turn { angle } = c {
                        *angle
                    } else {
                        0.0
                    }
                })
                .sum();
            assert!(
                (perfect.theta - total).abs() < 1e-9,
                "{figure} {variant:?}: θ = {}",
                perfect.theta
            );
            let has_straight = commands
                .iter()
                .any(|c| matches!(c, Command::Straight { .. }));
            let off = real.theta - total;
            if has_straight {
                // Only the first turn's ramp-down goes uncounted (in the straight);
                // the last turn's lies after the run ends.
                let predicted = ramp_turn * commands[0].carriage_target(1.0);
                println!(
                    "  {figure}: real θ off by {off:.5} rad, ramp-down predicts {predicted:.5}"
                );
                assert!(
                    (off - predicted).abs() < 0.05 * predicted.abs(),
                    "{figure} {variant:?}: θ off by {off}, predicted {predicted}"
                );
            } else {
                assert!(
                    off.abs() < 1e-9,
                    "{figure} {variant:?}: real θ off by {off}"
                );
            }
            let gap = (real.x - perfect.x).hypot(real.y - perfect.y);
            assert!(gap > 1e-4, "{figure} {variant:?}: ramps changed nothing");
        }
    }
}
