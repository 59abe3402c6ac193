//! Reduced models: a 60 s simulated run of each dynamic model on the
//! thesis' inputs (α_d = 0.1·t, d ramping to 0.3 m), and kinetostatic solves
//! per model. Throughput is in simulated seconds (or solves) per second.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use monodrive::control::{AlphaProfile, CarriagePlan, Inputs, MotorLaw};
use monodrive::motion::Pose;
use monodrive::params::Params;
use monodrive::reduced::dynamic::Dynamic;
use monodrive::reduced::kinetostatic::{solutions, Kinetostatic, Stance};
use monodrive::reduced::planar::Planar;
use monodrive::reduced::run::{run, Drive, DEFAULT_STEPPING};
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, Description};

const SIMULATED: f64 = 60.0;

fn models(c: &mut Criterion) {
    let p = Params::default();
    let desc = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    let mut group = c.benchmark_group("reduced");
    group.sample_size(10);
    group.throughput(Throughput::Elements(SIMULATED as u64));
    for (law_name, law) in [
        ("thesis_law", MotorLaw::Thesis { w: 10.0 }),
        ("computed_torque", MotorLaw::ComputedTorque { w: 2.0 }),
    ] {
        let inputs = Inputs {
            alpha: AlphaProfile::Ramp {
                rate: 0.1,
                start: 0.0,
            },
            law,
            carriage: CarriagePlan::hold(0.3, p.d_dot),
        };
        let drive = Drive {
            inputs: &inputs,
            commands: &[],
            d_max: desc.carriage_travel,
            start: Pose::default(),
            duration: SIMULATED,
            sample_every: 0.01,
            stepping: DEFAULT_STEPPING,
            tracker: None,
        };
        for variant in Variant::THESIS {
            let full = Dynamic::new(&desc, p.g, variant).unwrap();
            group.bench_function(
                format!("dynamic_4_1/{}/{law_name}", variant.as_str()),
                |b| b.iter(|| run(&full, &drive).unwrap()),
            );
            let planar = Planar::new(&desc, p.g, variant).unwrap();
            group.bench_function(
                format!("planar_5_2_2/{}/{law_name}", variant.as_str()),
                |b| b.iter(|| run(&planar, &drive).unwrap()),
            );
        }
    }
    group.finish();

    // Kinetostatic solves over a 61 × 21 grid of (d, γ), per model: the exact
    // eq. 3.1–3.5 by Newton on one foot and on two, the linearisations, and
    // all four at once as the harness solves them.
    let kin = Kinetostatic::from_description(&desc, p.g);
    let two_feet = Stance::TwoFeet {
        feet: desc.feet,
        foot_radius: desc.foot_radius,
    };
    let grid = || {
        (0..61).flat_map(|i| {
            (0..21).map(move |j| (-0.3 + 0.01 * f64::from(i), -1.5 + 0.15 * f64::from(j)))
        })
    };
    let mut group = c.benchmark_group("kinetostatic");
    group.throughput(Throughput::Elements(61 * 21));
    for (name, stance) in [("exact", Stance::OneFoot), ("two_feet", two_feet)] {
        group.bench_function(format!("{name}/solves_61x21"), |b| {
            b.iter(|| {
                grid()
                    .map(|(d, gamma)| kin.solve(d, gamma, stance).unwrap().r1)
                    .sum::<f64>()
            })
        });
    }
    for variant in Variant::THESIS {
        group.bench_function(format!("{}/solves_61x21", variant.as_str()), |b| {
            b.iter(|| {
                grid()
                    .map(|(d, _)| {
                        let linear = kin.linear(variant).unwrap();
                        kin.linear_equilibrium(&linear, d).r1
                    })
                    .sum::<f64>()
            })
        });
    }
    group.bench_function("all_models/solutions_61x21", |b| {
        b.iter(|| {
            grid()
                .map(|(d, gamma)| solutions(&desc, p.g, d, gamma).unwrap().len())
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
