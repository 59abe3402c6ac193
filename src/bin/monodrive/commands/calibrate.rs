//! `monodrive calibrate`: the reduced model's radii fitted to the multibody.

use super::{params, print_json};
use crate::cli::CalibrateArgs;
use monodrive::calibrate::{calibrate, Plan};
use monodrive::output::write_atomically;
use monodrive::robot::Robot;
use monodrive::Error;

/// Runs the calibration, prints the fit beside derived's, and writes `--out`.
pub(crate) fn run(a: &CalibrateArgs) -> Result<(), Error> {
    let p = params(&a.robot)?;
    let robot = Robot::new(&p)?;
    let plan = Plan {
        phases: a.phases as usize,
        ..Plan::default_for(robot.description.carriage_travel)
    };
    let c = calibrate(&robot, &plan)?;
    if a.json {
        print_json(&c);
    } else {
        let (c1, c2, r) = c.derived;
        println!(
            "{} multibody runs (d × motor speed × {} phases); ± the standard error over the phases",
            c.points.len(),
            plan.phases
        );
        println!(
            "{:<22} {:>20} {:>20} {:>20}",
            "", "c1", "c2 [m]", "R_min [m]"
        );
        for f in &c.fits {
            println!(
                "{:<22} {:>10.6} ± {:.1e} {:>10.6} ± {:.1e} {:>10.4} ± {:.1e}",
                format!("calibrated, {} rad/s", f.rate),
                f.c1.value,
                f.c1.standard_error,
                f.c2.value,
                f.c2.standard_error,
                f.r_min.value,
                f.r_min.standard_error
            );
        }
        println!("{:<22} {c1:>20.6} {c2:>20.6} {r:>20.4}", "derived");
    }
    if let Some(path) = &a.out {
        write_atomically(path, c.to_toml().as_bytes())?;
    }
    Ok(())
}
