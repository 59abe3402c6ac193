//! Multibody steps per second at dt = 1 ms with the default solver settings,
//! and how they scale with the feet per wheel (the default robot has 16), and
//! with the substeps on the default robot. MuJoCo on the same URDF:
//! `benches/mujoco/run.sh`.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use monodrive::control::{AlphaProfile, CarriagePlan, MotorLaw};
use monodrive::multibody::{Inputs, MultibodySim, Settings};
use monodrive::params::Params;
use monodrive::robot::generate_urdf;

const STEPS: u64 = 500;

/// Times `STEPS` steps of a fresh robot of `feet` per wheel under `settings`.
fn bench_steps(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    feet: u32,
    settings: Settings,
) {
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
    group.bench_function(name, |b| {
        b.iter_batched(
            || {
                let settings = settings.clone();
                MultibodySim::new(&urdf, "<generated>", settings, params.g, inputs.clone()).unwrap()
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

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("multibody");
    group.sample_size(10);
    group.throughput(Throughput::Elements(STEPS));
    for feet in [4u32, 8, 16, 32] {
        bench_steps(
            &mut group,
            &format!("steps_feet_{feet}"),
            feet,
            Settings::default(),
        );
    }
    for substeps in [1usize, 4] {
        let settings = Settings {
            solver_iterations: substeps,
            ..Settings::default()
        };
        bench_steps(
            &mut group,
            &format!("steps_feet_16_substeps_{substeps}"),
            16,
            settings,
        );
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
