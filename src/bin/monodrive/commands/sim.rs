//! `monodrive sim`: one multibody run on a ramped motor and a held carriage.

use super::{params, print_json};
use crate::cli::{Law, SimArgs};
use monodrive::control::MotorLaw;
use monodrive::multibody::{simulate, SimRequest};
use monodrive::params::Params;
use monodrive::robot::generate_urdf;
use monodrive::Error;

/// Simulates, writes `--samples` if asked, and prints the run's summary.
pub(crate) fn run(a: &SimArgs) -> Result<(), Error> {
    let (urdf, file, g) = match &a.urdf {
        Some(path) => (
            std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?,
            path.display().to_string(),
            Params::default().g,
        ),
        None => {
            let p = params(&a.robot)?;
            (generate_urdf(&p), "<generated>".to_string(), p.g)
        }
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
    request.settings.g = g;
    let run = simulate(&urdf, &file, &request)?;
    if let Some(path) = &a.samples {
        let json = run.samples_json(&request).to_string();
        monodrive::output::write_atomically(path, json.as_bytes())?;
    }
    if a.json {
        print_json(&run.summary);
    } else {
        print!("{run}");
    }
    Ok(())
}
