//! `monodrive urdf` (print the generated URDF) and `urdf check FILE`.

use super::{params, print_json};
use crate::cli::{RobotArgs, UrdfCommand};
use monodrive::robot::{generate_urdf, load_urdf_file, Base, CheckReport, LoadOptions};
use monodrive::Error;

/// Prints the URDF of `robot`'s parameters, or what loading `check`'s file gave.
pub(crate) fn run(check: Option<UrdfCommand>, robot: &RobotArgs) -> Result<(), Error> {
    match check {
        None => print!("{}", generate_urdf(&params(robot)?)),
        Some(UrdfCommand::Check {
            file,
            json,
            allow_large,
            fixed_base,
            floating_base,
        }) => {
            let base = match (fixed_base, floating_base) {
                (true, _) => Base::Fixed,
                (_, true) => Base::Floating,
                _ => Base::Conventional,
            };
            let options = LoadOptions {
                allow_large,
                base,
                ..LoadOptions::default()
            };
            let robot = load_urdf_file(&file, &options)?;
            let report = CheckReport::new(&robot);
            if json {
                print_json(&report);
            } else {
                print!("{report}");
            }
        }
    }
    Ok(())
}
