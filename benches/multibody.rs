//! Multibody steps per second at dt = 1 ms with the default solver settings,
//! and how they scale with the feet per wheel (the default robot has 16), and
//! with the substeps on the default robot. MuJoCo on the same URDF:
//! `benches/mujoco/run.sh`.
//!
//! First it prints where a step's time goes, phase by phase of Rapier's
//! pipeline (its own counters, with `--features profiler`: Rapier's timers
//! cost about 5 % of a step, so they are off otherwise), and what the
//! harness spends around the pipeline, so each patch shows what it moved.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use monodrive::control::{AlphaProfile, CarriagePlan, THESIS_ALPHA_RATE, THESIS_DRIVE};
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
    let inputs = thesis_law(THESIS_ALPHA_RATE, 0.0, &params);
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

/// The default robot walking (α_d = 1·t, d = 0.3) for `STEPS` steps, each
/// phase's mean time per step, printed as a table.
fn breakdown(_: &mut Criterion) {
    let params = Params::default();
    let urdf = generate_urdf(&params);
    let inputs = thesis_law(1.0, 0.3, &params);
    let mut sim =
        MultibodySim::new(&urdf, "<generated>", Settings::default(), params.g, inputs).unwrap();
    let steps = 4 * STEPS;
    let mut phases = [0.0f64; 13];
    let clock = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().unwrap();
        let c = &sim.robot().world.physics_pipeline.counters;
        let (st, cd, so) = (&c.stages, &c.cd, &c.solver);
        let times = [
            c.step_time.time_ms(),
            st.user_changes.time_ms(),
            st.update_time.time_ms(),
            st.collision_detection_time.time_ms(),
            cd.broad_phase_time.time_ms(),
            cd.narrow_phase_time.time_ms(),
            st.island_construction_time.time_ms(),
            st.island_constraints_collection_time.time_ms(),
            st.solver_time.time_ms(),
            so.velocity_assembly_time.time_ms(),
            so.velocity_resolution_time.time_ms(),
            so.velocity_update_time.time_ms(),
            so.velocity_writeback_time.time_ms(),
        ];
        for (sum, t) in phases.iter_mut().zip(times) {
            *sum += t;
        }
    }
    let wall = clock.elapsed().as_secs_f64() * 1e3;
    let names = [
        "Rapier's step (all of the below)",
        "  user changes",
        "  update (forward kinematics, mass matrices)",
        "  collision detection",
        "    broad phase",
        "    narrow phase",
        "  island construction",
        "  constraints collection",
        "  solver",
        "    velocity assembly (Jacobians, factorisation)",
        "    velocity resolution (PGS)",
        "    velocity update (integration)",
        "    writeback",
    ];
    let per_step = |ms: f64| 1e3 * ms / steps as f64;
    println!("\nmultibody: where a step's time goes (default robot walking, α_d = 1·t, d = 0.3, {steps} steps; Rapier's counters)");
    println!("{:<50} {:>10} {:>8}", "phase", "µs/step", "share");
    let row = |name: &str, ms: f64| {
        println!(
            "{name:<50} {:>10.1} {:>7.1}%",
            per_step(ms),
            100.0 * ms / wall
        );
    };
    for (name, ms) in names.iter().zip(phases) {
        row(name, ms);
    }
    row(
        "the harness around it (servos, state, guards)",
        wall - phases[0],
    );
    row("the whole step", wall);
    if phases[0] == 0.0 {
        println!("(Rapier's timers are off in this build: `cargo bench --bench multibody --features profiler` times each phase)");
    }
}

criterion_group!(benches, breakdown, steps);
criterion_main!(benches);

/// The thesis' motor law on α_d = `rate`·t, the carriage held at `d`.
fn thesis_law(rate: f64, d: f64, params: &Params) -> Inputs {
    Inputs {
        alpha: AlphaProfile::Ramp { rate, start: 0.0 },
        law: THESIS_DRIVE.law,
        carriage: CarriagePlan::hold(d, params.d_dot),
    }
}
