//! `monodrive plan`: the shortest Dubins word and the d(t) that drives it.

use super::{params, print_json};
use crate::cli::PlanArgs;
use monodrive::calibrate;
use monodrive::control::THESIS_ALPHA_RATE;
use monodrive::control::THESIS_DRIVE;
use monodrive::planning::{carriage_profile, dubins};
use monodrive::reduced::kinetostatic::Kinetostatic;
use monodrive::reduced::steering::Steering;
use monodrive::reduced::Variant;
use monodrive::robot::Robot;
use monodrive::Error;

/// Plans from `--from` to `--to` on the variant's minimum turning radius.
pub(crate) fn run(a: &PlanArgs) -> Result<(), Error> {
    let p = params(&a.robot)?;
    let mut robot = Robot::new(&p)?;
    let (variant, transitions) = (a.variant, a.transitions);
    if variant == Variant::Calibrated {
        let fitted = match &a.calibration {
            Some(file) => calibrate::read(file)?,
            None => fitted_radii(&robot)?,
        };
        robot.description.calibrated = Some(fitted);
    }
    let desc = &robot.description;
    let kin = Kinetostatic::from_description(desc, p.g);
    let radius = Steering::new(&kin, variant)?
        .turning_radius(desc.carriage_travel)
        .abs();
    let plan = dubins::shortest(a.from, a.to, radius)?;
    let profile = carriage_profile(
        desc,
        p.g,
        a.from,
        &plan.commands,
        transitions,
        variant,
        (&THESIS_DRIVE.alpha, THESIS_DRIVE.law),
        1e5,
    )?;
    if a.json {
        let out = serde_json::json!({ "plan": plan, "profile": profile });
        print_json(&out);
    } else {
        println!(
            "{} for minimum turning radius {:.4} m ({}): total length {:.4} m",
            plan.word,
            plan.radius,
            variant.as_str(),
            plan.length
        );
        for s in &plan.segments {
            println!("  {}  {:.4} m", s.kind, s.length);
        }
        println!(
            "d(t) at d_dot = {} m/s (alpha_d = 0.1 t, thesis motor law), from the planar model:",
            profile.d_dot
        );
        for (t, d) in &profile.targets {
            println!("  from t = {t:9.3} s  head for d = {d:+.3} m");
        }
        match profile.finished_at {
            Some(t) => println!(
                "done at t = {t:.3} s at ({:.4}, {:.4}, {:.4})",
                profile.end.x, profile.end.y, profile.end.theta
            ),
            None => println!(
                "not done within the time limit; reached ({:.4}, {:.4}, {:.4})",
                profile.end.x, profile.end.y, profile.end.theta
            ),
        }
    }
    Ok(())
}

/// The radii fitted on the multibody at the thesis' motor speed, from the
/// calibration cache ([`calibrate::cache`]) when it holds this robot's.
fn fitted_radii(robot: &Robot) -> Result<monodrive::robot::Linear, Error> {
    use calibrate::cache::{default_dir, on_disk, Source};
    let Some(dir) = default_dir() else {
        eprintln!("calibrating the radii on the multibody at the thesis' motor speed (~20 s; --calibration FILE.toml skips it; no cache directory: set MONODRIVE_CACHE)");
        return calibrate::cached(robot, THESIS_ALPHA_RATE);
    };
    eprintln!("the radii fitted on the multibody at the thesis' motor speed: from the cache in {} if it has them, else fitted now (~20 s; --calibration FILE.toml skips it)", dir.display());
    let (linear, source) = on_disk(robot, THESIS_ALPHA_RATE, &dir)?;
    match source {
        Source::Cached(path) => eprintln!("used the cached calibration {}", path.display()),
        Source::Fitted(Some(why)) => {
            eprintln!("fitted anew: the cache entry could not be used ({why})")
        }
        Source::Fitted(None) => eprintln!("fitted, and cached for the next plan"),
    }
    Ok(linear)
}
