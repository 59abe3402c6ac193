//! `as_printed` against `derived`: every formula where they differ, sized at
//! Table 3.1 (the default robot), printed as the table the docs quote.

use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, MotorLaw};
use monodrive::motion::Pose;
use monodrive::params::Params;
use monodrive::reduced::dynamic::Dynamic;
use monodrive::reduced::kinetostatic::{Kinetostatic, Stance};
use monodrive::reduced::planar::Planar;
use monodrive::reduced::run::{run, Drive, ReducedModel, DEFAULT_STEPPING};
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
        tracker: None,
    };
    run(model, &drive).unwrap().samples.last().unwrap().x
}

#[test]
fn as_printed_and_derived_differ_where_the_table_says() {
    let p = Params::default();
    let desc = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    let kin = Kinetostatic::from_description(&desc, p.g);
    let d = desc.carriage_travel;
    let [printed, derived] = Variant::THESIS.map(|v| Steering::new(&kin, v).unwrap());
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
    let full = Variant::THESIS.map(|v| x_after_20_s(&Dynamic::new(&desc, p.g, v).unwrap()));
    let flat = Variant::THESIS.map(|v| x_after_20_s(&Planar::new(&desc, p.g, v).unwrap()));
    row("x after 20 s, d = 0, 4.1 model", full[0], full[1], "m");
    row("x after 20 s, d = 0, 5.2.2 model", flat[0], flat[1], "m");
    // What the table claims, each in closed form.
    let beta_d = (2.0 * c1d * d / desc.ls).atan();
    assert!(
        (rp / rd - c1d / (c1p * beta_d.cos())).abs() < 1e-12,
        "stated radii: (ls/2)·c2/(c1·d) against the cone's"
    );
    assert!(
        (circled / rp - 2.0 / desc.ls).abs() < 1e-9,
        "as printed, θ̇ = c1·d·φ̇ drops 2/ls"
    );
    assert!(
        (tp / td - c1p * d / beta_d.sin()).abs() < 1e-12,
        "θ̇/φ̇: c1·d against sin β"
    );
    // The derived c1 is the slope of eq. 3.1–3.5 at d = 0 for this robot too.
    let h = 1e-4;
    let r1 = |d: f64| kin.solve(d, 0.0, Stance::OneFoot).unwrap().r1;
    let slope = (r1(h) - r1(-h)) / (2.0 * h);
    assert!(
        (slope - c1d).abs() < 1e-4 * c1d,
        "slope {slope} vs derived c1 {c1d}"
    );
    // The printed c1 is the formula of 3.2 with β at d = ls/2.
    let beta_half = kin.solve(desc.ls / 2.0, 0.0, Stance::OneFoot).unwrap().beta;
    assert!((c1p - (p.r0 - (p.m1 * p.g / 2.0 + p.m2 * p.g) * beta_half.cos() / p.k)).abs() < 1e-15);
    // The stiff thesis law holds α = α_d and the pendulum hangs (γ ≈ 0), so the
    // disk turns by φ ≈ α_d(20 s) = 2 rad the way its γ makes it: x ≈ r·2 for
    // `derived` (γ = α − φ), x ≈ −r·2 for the printed 4.1 (γ = α + φ), and half
    // of r·2 for the printed 5.2.2 (x = ∫ (r/2)·φ̇).
    let r2 = 2.0 * kin.c2();
    for (x, expected) in [
        (full[0], -r2),
        (full[1], r2),
        (flat[0], r2 / 2.0),
        (flat[1], r2),
    ] {
        assert!(
            (x - expected).abs() < 0.01 * r2,
            "x = {x}, expected ≈ {expected}"
        );
    }
    // Without the pendulum's own spin (J3 = 0) the two planar models share their
    // dynamics (γ = α − φ in both), so the printed x is exactly half.
    let spinless = |variant| {
        let mut flat = Planar::new(&desc, p.g, variant).unwrap();
        flat.robot.body.j3 = 0.0;
        x_after_20_s(&flat)
    };
    let (flat_p, flat_d) = (spinless(Variant::AsPrinted), spinless(Variant::Derived));
    assert!(
        (flat_p / flat_d - 0.5).abs() < 1e-9,
        "5.2.2 x-integral: {flat_p} vs {flat_d}"
    );
}

/// `carriage_for_curvature` inverts each variant's path curvature
/// θ̇/v = heading_rate/speed: at the d it returns, the curvature is the one asked.
#[test]
fn carriage_for_curvature_inverts_the_path_curvature() {
    let p = Params::default();
    let d = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    let kin = Kinetostatic::from_description(&d, p.g);
    for variant in [Variant::AsPrinted, Variant::Derived] {
        let s = Steering::new(&kin, variant).unwrap();
        for carriage in [-0.3, -0.05, 0.0, 0.12, 0.3] {
            let curvature = s.heading_rate(carriage).value / s.speed(carriage).value;
            let back = s.carriage_for_curvature(curvature);
            assert!(
                (back - carriage).abs() < 1e-12,
                "{variant:?}: {carriage} → {back}"
            );
        }
    }
}
