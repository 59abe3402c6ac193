//! `monodrive speed-accuracy`: one dynamic job's multibody over a grid of solver settings.

use crate::cli::SpeedAccuracyArgs;
use monodrive::{scenario, validate, Error};

/// Runs the study and writes its report, table and plot.
pub(crate) fn run(a: &SpeedAccuracyArgs) -> Result<(), Error> {
    use validate::speed_accuracy::{base_pgs, grid, reference, run_study, write_study};
    let jobs = scenario::select(Some(&a.scenario), Default::default())?;
    let [job] = jobs.as_slice() else {
        return Err(Error::Argument {
            flag: "--scenario",
            value: a.scenario.clone(),
            message: format!("matches {} jobs; expected one", jobs.len()),
        });
    };
    let study = run_study(job, reference(base_pgs(job)), &grid(job), &|done, total| {
        eprint!("\rspeed-accuracy: {done}/{total} runs");
    })?;
    eprintln!();
    for file in write_study(&a.out, &study)? {
        println!("wrote {file}");
    }
    Ok(())
}
