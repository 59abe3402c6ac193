//! MCAP logging: the cost of writing a job's log against the cost of
//! running it. `small.toml` (1.5 s of multibody and two reduced variants at
//! 100 Hz) is run once; the bench then times `run_job` and `write_job` alone.
//! Throughput of the writer is reported in bytes written per second.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use monodrive::recording::write_job;
use monodrive::scenario::load_files;
use monodrive::validate::run_job;

fn logging(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenarios/good/small.toml");
    let job = load_files(&[path], Default::default()).unwrap().remove(0);
    let out = run_job(&job, &|_| {});
    let file = std::env::temp_dir().join(format!("monodrive-bench-{}.mcap", std::process::id()));
    write_job(&file, &out).unwrap();
    let bytes = std::fs::metadata(&file).unwrap().len();
    let messages = monodrive::recording::inspect::summarise(&file)
        .unwrap()
        .messages;
    println!("small.mcap: {bytes} bytes, {messages} messages");

    let mut group = c.benchmark_group("logging");
    group.sample_size(10);
    group.bench_function("run_job small (1.5 s simulated)", |b| {
        b.iter(|| run_job(&job, &|_| {}))
    });
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function("write_job small", |b| {
        b.iter(|| write_job(&file, &out).unwrap())
    });
    group.throughput(Throughput::Elements(messages));
    group.bench_function("write_job small (messages)", |b| {
        b.iter(|| write_job(&file, &out).unwrap())
    });
    group.finish();
    std::fs::remove_file(&file).unwrap();
}

criterion_group!(benches, logging);
criterion_main!(benches);
