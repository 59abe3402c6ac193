//! Accuracy baselines: a fast subset of the catalog against the
//! committed `baselines/catalog.json`, so a physics regression fails CI; and a
//! deliberately perturbed baseline that the check must catch, by name.

use monodrive::scenario::{catalog, Job, Metric};
use monodrive::validate::baseline::{Baseline, Change, Tolerance};
use monodrive::validate::validate;
use std::path::Path;

/// Reduced-only figures, a kinetostatic multibody job and a short walk on 8 feet: ~10 s.
const SUBSET: &[&str] = &[
    "fig-3.4",
    "fig-3.5",
    "fig-5.5",
    "fig-5.9",
    "fig-3.9[ls-8]",
    "validity-feet[feet-8-d-0.3]",
];

fn subset() -> Vec<Job> {
    SUBSET
        .iter()
        .flat_map(|p| catalog(Some(p)).unwrap())
        .collect()
}

#[test]
fn the_fast_subset_matches_the_committed_baseline_and_a_perturbation_is_caught() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("baselines/catalog.json");
    let baseline = Baseline::load(&path).unwrap();
    let jobs = subset();
    assert_eq!(jobs.len(), SUBSET.len());
    let outputs = validate(&jobs, 2, false, None).unwrap();
    let records = monodrive::validate::records(&outputs);
    // Exact couplings: every follower foot sits on its leader to rounding.
    for o in &outputs {
        for run in o.report.runs.iter().filter(|r| r.run == "multibody") {
            assert!(
                run.constraint_drift <= 1e-12,
                "{}: coupling drift {:e} m",
                o.report.name,
                run.constraint_drift
            );
        }
    }
    let drifts = baseline.compare(&records);
    let listed: Vec<String> = drifts.iter().map(|d| d.to_string()).collect();
    assert!(
        drifts.is_empty(),
        "the physics moved:\n{}",
        listed.join("\n")
    );

    // Move one metric by 10 %: exactly that one is reported, with both values.
    let mut perturbed = baseline.clone();
    let entry = perturbed
        .scenarios
        .get_mut("validity-feet[feet-8-d-0.3]")
        .and_then(|c| c.get_mut("derived vs multibody"))
        .and_then(|m| m.get_mut(&Metric::HeadingChangeRelative))
        .unwrap();
    let old = entry.unwrap();
    *entry = Some(old * 1.1);
    let drifts = perturbed.compare(&records);
    assert_eq!(drifts.len(), 1, "{drifts:?}");
    let message = drifts[0].to_string();
    for part in [
        "validity-feet[feet-8-d-0.3]".to_string(),
        "derived vs multibody".to_string(),
        "heading_change_relative".to_string(),
        format!("moved from {:e} to ", old * 1.1),
    ] {
        assert!(message.contains(&part), "{part:?} not in {message:?}");
    }
    // The value it moved to is this run's, which matches the baseline within
    // its tolerance (not necessarily to the bit).
    let now: f64 = message.rsplit(" to ").next().unwrap().parse().unwrap();
    assert!((now - old).abs() <= 1e-6 * old.abs(), "{message}");
    // A comparison the run no longer makes is reported too.
    let mut extra = baseline.clone();
    let comparisons = extra.scenarios.get_mut("fig-5.5").unwrap();
    let kept = comparisons.values().next().unwrap().clone();
    comparisons.insert("exact vs thesis".into(), kept);
    let drifts = extra.compare(&records);
    assert!(
        drifts.len() == 1
            && drifts[0].change == Change::MissingFromRun
            && drifts[0]
                .to_string()
                .contains("fig-5.5 exact vs thesis: missing from this run"),
        "{drifts:?}"
    );
}

#[test]
fn a_tolerance_is_absolute_plus_relative() {
    let t = Tolerance {
        relative: 1e-3,
        absolute: 1e-6,
    };
    assert!(t.allows(1.0, 1.0 + 1e-3));
    assert!(!t.allows(1.0, 1.0 + 1.1e-3 + 1e-6));
    assert!(t.allows(0.0, 1e-6) && !t.allows(0.0, 2e-6));
}
