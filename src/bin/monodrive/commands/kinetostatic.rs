//! `monodrive kinetostatic`: eq. 3.1–3.5 and their linearisations at one (d, γ).

use super::{params, print_json};
use crate::cli::KinetostaticArgs;
use clap::ValueEnum;
use monodrive::reduced::kinetostatic;
use monodrive::robot::{generate_urdf, Description};
use monodrive::Error;

/// Prints r1, r2, β, R1, R2 and the shaft height of each model.
pub(crate) fn run(a: &KinetostaticArgs) -> Result<(), Error> {
    let p = params(&a.robot)?;
    let desc = Description::from_urdf(&generate_urdf(&p), "<generated>")?;
    let rows: Vec<_> = kinetostatic::solutions(&desc, p.g, a.d, a.gamma)?
        .into_iter()
        .filter(|s| a.variant.is_none_or(|m| m == s.model))
        .collect();
    if a.json {
        print_json(&rows);
    } else {
        println!("d = {} m, gamma = {} rad", a.d, a.gamma);
        println!(
            "{:<11} {:>9} {:>9} {:>10} {:>8} {:>8} {:>10}",
            "model", "r1 [m]", "r2 [m]", "beta [rad]", "R1 [N]", "R2 [N]", "height [m]"
        );
        for s in rows {
            let e = &s.equilibrium;
            println!(
                "{:<11} {:>9.6} {:>9.6} {:>10.6} {:>8.4} {:>8.4} {:>10.6}",
                s.model.to_possible_value().expect("named").get_name(),
                e.r1,
                e.r2,
                e.beta,
                e.load1,
                e.load2,
                s.height
            );
        }
    }
    Ok(())
}
