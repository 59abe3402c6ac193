//! `monodrive sim`: one multibody run on a ramped motor and a held carriage.

use super::urdf::body_options;
use super::{params, print_json};
use crate::cli::{Law, SimArgs};
use monodrive::control::MotorLaw;
use monodrive::multibody::Settings;
use monodrive::params::Params;
use monodrive::recording::live;
use monodrive::robot::{load_urdf_str, LoadOptions, Robot};
use monodrive::run::{simulate, simulate_passive, SimRequest};
use monodrive::Error;
use std::path::Path;

/// Simulates, writes `--samples` and `--log` if asked, and prints the run's
/// summary; a URDF that is not a monodrive robot runs passively.
pub(crate) fn run(a: &SimArgs) -> Result<(), Error> {
    let robot = match &a.urdf {
        Some(path) => {
            let options = LoadOptions {
                allow_large: a.allow_large,
                ..body_options(&a.base, &a.meshes)
            };
            match Robot::from_file(path, options.clone(), Params::default().g) {
                Err(Error::NotMonodrive { message, .. }) => {
                    return passive(a, path, options, &message)
                }
                robot => robot?,
            }
        }
        None => Robot::new(&params(&a.robot)?)?,
    };
    let law = match a.law {
        Law::Thesis => MotorLaw::Thesis { w: a.w },
        Law::ComputedTorque => MotorLaw::ComputedTorque { w: a.w },
        Law::Free => MotorLaw::Free,
    };
    let mut request = SimRequest {
        duration: a.duration,
        d: a.d,
        alpha_rate: a.alpha_rate,
        law,
        allow_large: a.allow_large,
        ..SimRequest::default()
    };
    request.settings = settings(a);
    let live = a
        .live
        .options(Some(1.0))
        .map(|o| live::start(&o))
        .transpose()?;
    let run = match &live {
        Some(live) => live::simulate_live(live, &robot, &request)?,
        None => simulate(&robot, &request)?,
    };
    if let Some(path) = &a.samples {
        let json = run.samples_json(&robot, &request).to_string();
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
    if let Some(live) = live {
        eprintln!("{}", live.stop());
    }
    Ok(())
}

/// The solver settings of the command line.
fn settings(a: &SimArgs) -> Settings {
    Settings {
        slope: a.slope,
        start_rate: a.start_rate,
        ..Settings::with_steps(a.dt, a.substeps, a.pgs)
    }
}

/// Runs a URDF that is not a monodrive robot (`why`) passively, logs it if
/// asked, and prints what happened.
fn passive(a: &SimArgs, path: &Path, mut options: LoadOptions, why: &str) -> Result<(), Error> {
    if a.live.live.is_some() {
        return Err(Error::Argument {
            flag: "--live",
            value: path.display().to_string(),
            message: format!(
                "streams a monodrive robot's run, and this URDF runs passively ({why})"
            ),
        });
    }
    if a.samples.is_some() || a.json {
        return Err(Error::Argument {
            flag: "--urdf",
            value: path.display().to_string(),
            message: format!("--samples and --json need a monodrive robot ({why})"),
        });
    }
    let request = SimRequest {
        duration: a.duration,
        allow_large: a.allow_large,
        settings: settings(a),
        ..SimRequest::default()
    };
    request.validate_run()?;
    let urdf = monodrive::robot::read_urdf(path, a.allow_large)?;
    let file = path.display().to_string();
    options.urdf_dir = path.parent().map(Path::to_path_buf);
    let loaded = load_urdf_str(&urdf, &file, &options)?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    println!("{file} is not a monodrive robot ({why}): it runs passively");
    let g = Params::default().g;
    let run = simulate_passive(
        loaded,
        a.duration,
        &request.settings,
        g,
        request.sample_every,
    )?;
    if let Some(log) = &a.log {
        monodrive::recording::write_passive(log, &urdf, &file, &options, &request.settings, &run)?;
    }
    print!("{run}");
    Ok(())
}
