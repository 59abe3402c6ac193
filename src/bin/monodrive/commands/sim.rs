//! `monodrive sim`: one multibody run on a ramped motor and a held carriage.

use super::urdf::mesh_options;
use super::{params, print_json};
use crate::cli::{Law, SimArgs};
use monodrive::control::MotorLaw;
use monodrive::multibody::{simulate, SimRequest};
use monodrive::params::Params;
use monodrive::robot::{LoadOptions, Robot};
use monodrive::Error;

/// Simulates, writes `--samples` and `--log` if asked, and prints the run's summary.
pub(crate) fn run(a: &SimArgs) -> Result<(), Error> {
    let robot = match &a.urdf {
        Some(path) => {
            let options = LoadOptions {
                allow_large: a.allow_large,
                ..mesh_options(&a.meshes)
            };
            Robot::from_file(path, options, Params::default().g)?
        }
        None => Robot::new(&params(&a.robot)?)?,
    };
    let law = match a.law {
        Law::Thesis => MotorLaw::Thesis { w: a.w },
        Law::ComputedTorque => MotorLaw::ComputedTorque { w: a.w },
    };
    let mut request = SimRequest {
        duration: a.duration,
        d: a.d,
        alpha_rate: a.alpha_rate,
        law,
        allow_large: a.allow_large,
        ..SimRequest::default()
    };
    request.settings.dt = a.dt;
    request.settings.solver_iterations = a.substeps;
    request.settings.internal_pgs_iterations = a.pgs;
    request.settings.g = robot.g;
    let run = simulate(&robot, &request)?;
    if let Some(path) = &a.samples {
        let json = run.samples_json(&request).to_string();
        monodrive::output::write_atomically(path, json.as_bytes())?;
    }
    if let Some(path) = &a.log {
        monodrive::recording::write_sim(path, &robot, &request, &run)?;
    }
    if a.json {
        print_json(&run.summary);
    } else {
        print!("{run}");
    }
    Ok(())
}
