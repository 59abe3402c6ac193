//! Multibody steps per second of the default robot at dt = 1 ms (issue 2).
//! Reference: MuJoCo 4.0 steps a comparable 16-foot model at ~68,000 steps/s.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use monodrive::control::{AlphaProfile, CarriagePlan, MotorLaw};
use monodrive::multibody::{Inputs, MultibodySim, Settings};
use monodrive::params::Params;
use monodrive::robot::generate_urdf;

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("multibody");
    group.sample_size(10);
    for feet in [8u32, 16] {
        let params = Params {
            feet,
            ..Params::default()
        };
        let urdf = generate_urdf(&params);
        let inputs = Inputs {
            alpha: AlphaProfile::Ramp {
                rate: 0.1,
                start: 0.0,
            },
            law: MotorLaw::Thesis { w: 10.0 },
            carriage: CarriagePlan::hold(0.0, params.d_dot),
        };
        const STEPS: u64 = 500;
        group.throughput(Throughput::Elements(STEPS));
        group.bench_function(format!("steps_feet_{feet}"), |b| {
            b.iter_batched(
                || {
                    MultibodySim::new(&urdf, "<generated>", Settings::default(), inputs.clone())
                        .unwrap()
                },
                |mut sim| {
                    for _ in 0..STEPS {
                        sim.step().unwrap();
                    }
                    sim
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
