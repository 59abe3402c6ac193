//! `as_printed` against `derived`: every formula where they differ, sized at
//! Table 3.1 (the default robot), printed as the table the docs quote.

use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, MotorLaw};
use monodrive::params::Params;
use monodrive::reduced::dynamic::Dynamic;
use monodrive::reduced::kinetostatic::Kinetostatic;
use monodrive::reduced::planar::Planar;
use monodrive::reduced::run::{run, Drive, Pose, ReducedModel, DEFAULT_STEPPING};
use monodrive::reduced::steering::Steering;
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, Description};
use std::f64::consts::TAU;

fn x_after_20_s<const N: usize>(model: &impl ReducedModel<N>) -> f64 {
    let inputs = Inputs {
        alpha: AlphaProfile::Ramp {
            rate: 0.1,
            start: 0.0,
        },
        law: MotorLaw::Thesis { w: 10.0 },
        carriage: CarriagePlan::hold(0.0, 0.15),
    };
    let drive = Drive {
        inputs: &inputs,
        commands: &[],
        d_max: 0.3,
        start: Pose::default(),
        duration: 20.0,
        sample_every: 20.0,
        stepping: DEFAULT_STEPPING,
    };
    run(model, &drive).unwrap().samples.last().unwrap().x
}

#[test]
fn as_printed_and_derived_differ_where_the_table_says() {
    let p = Params::default();
    let desc = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    let kin = Kinetostatic::from_description(&desc, p.g);
    let d = desc.carriage_travel;
    let [printed, derived] = Variant::ALL.map(|v| Steering::new(&kin, v).unwrap());
    let row = |name: &str, a: f64, b: f64, unit: &str| {
        println!(
            "| {name} | {a:.5} | {b:.5} | {unit} | {:+.1} % |",
            100.0 * (a - b) / b
        );
        (a, b)
    };
    println!("| quantity | as_printed | derived | unit | printed vs derived |");
    println!("|---|---|---|---|---|");
    let (c1p, c1d) = row(
        "c1",
        printed.linear.c1,
        derived.linear.c1,
        "m (printed) / 1 (derived)",
    );
    let (rp, rd) = row(
        "R_min at d_max (stated)",
        printed.turning_radius(d),
        derived.turning_radius(d),
        "m",
    );
    let circled = printed.speed(d).value / printed.heading_rate(d).value;
    row(
        "R_min at d_max (driven: ρ/κ)",
        circled,
        derived.turning_radius(d),
        "m",
    );
    let (tp, td) = row(
        "θ per wheel revolution at d_max",
        TAU * printed.heading_rate(d).value,
        TAU * derived.heading_rate(d).value,
        "rad",
    );
    let full = Variant::ALL.map(|v| x_after_20_s(&Dynamic::new(&desc, p.g, v).unwrap()));
    let flat = Variant::ALL.map(|v| x_after_20_s(&Planar::new(&desc, p.g, v).unwrap()));
    row("x after 20 s, d = 0, 4.1 model", full[0], full[1], "m");
    row("x after 20 s, d = 0, 5.2.2 model", flat[0], flat[1], "m");
    // What the table claims:
    assert!(
        c1p < c1d / 3.0,
        "the printed c1 is a quarter of the derived one"
    );
    assert!(
        (rp / rd - 3.89).abs() < 0.1,
        "stated R_min ratio {}",
        rp / rd
    );
    assert!((circled / rp - 2.0 / desc.ls).abs() < 1e-9);
    assert!(
        (tp / td - 0.0746).abs() < 0.005,
        "θ per revolution ratio {}",
        tp / td
    );
    assert!(
        (full[0] + full[1]).abs() < 0.02 * full[1],
        "the printed 4.1 model rolls backwards as far"
    );
    assert!(
        (flat[0] / flat[1] - 0.5).abs() < 0.01,
        "the printed x-integral has r/2"
    );
}
