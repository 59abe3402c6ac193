//! The main job's wall time — the whole embedded catalog on every core, with
//! its MCAP logs — and a parameter sweep's speed-up from 1 to 2 threads
//! (`validity-speed`: 8 jobs). Each is timed `MONODRIVE_BENCH_REPEAT` times
//! (default 3; a catalog run takes about a minute on 2 cores), and printed as
//! median [min, max].
//!
//! A plain `main` rather than criterion: criterion takes at least 10 samples,
//! 10 minutes for the catalog. It ignores criterion's flags, and runs only when
//! no filter is given or the filter is part of "catalog".

use monodrive::scenario::{catalog, select};
use monodrive::validate::validate;
use std::time::Instant;

fn median_spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

/// Seconds per run of `jobs` on `threads` (0: every core), `repeat` times.
fn time(jobs: &[monodrive::scenario::Job], threads: usize, logs: bool, repeat: usize) -> Vec<f64> {
    let dir = std::env::temp_dir().join(format!("monodrive-bench-catalog-{}", std::process::id()));
    let times = (0..repeat)
        .map(|_| {
            let clock = Instant::now();
            let writer = logs.then(|| monodrive::recording::log_writer(&dir).expect("a log dir"));
            let after_each = writer.as_ref().map(|w| w as monodrive::validate::AfterJob);
            let outputs = validate(jobs, threads, false, after_each).expect("the catalog runs");
            assert!(monodrive::validate::all_as_expected(
                &monodrive::validate::records(&outputs)
            ));
            clock.elapsed().as_secs_f64()
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    times
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut filter = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--save-baseline" | "--baseline" | "--load-baseline" | "--sample-size"
            | "--measurement-time" | "--warm-up-time" => {
                args.next();
            }
            s if !s.starts_with('-') => filter = Some(a.clone()),
            _ => {}
        }
    }
    if filter.is_some_and(|f| !"catalog".contains(f.as_str())) {
        return;
    }
    let repeat = std::env::var("MONODRIVE_BENCH_REPEAT")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(3usize)
        .max(1);
    let show = |name: &str, (m, lo, hi): (f64, f64, f64)| {
        println!("{name:40} {m:8.2} s  [{lo:.2}, {hi:.2}]  ({repeat} runs)");
    };
    let all = catalog(None).expect("the embedded catalog parses");
    show(
        &format!("catalog/whole_{}_jobs_with_logs", all.len()),
        median_spread(time(&all, 0, true, repeat)),
    );
    let sweep =
        select(Some("validity-speed"), Default::default()).expect("the sweep is in the catalog");
    let one = median_spread(time(&sweep, 1, false, repeat));
    let two = median_spread(time(&sweep, 2, false, repeat));
    show("catalog/validity_speed_1_thread", one);
    show("catalog/validity_speed_2_threads", two);
    println!(
        "catalog/validity_speed_speedup_1_to_2      {:.2}x (median over median)",
        one.0 / two.0
    );
}
