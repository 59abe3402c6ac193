//! How the report and the findings write numbers: one place, so that both
//! (and the terminal's tables) print a value the same way.

use crate::scenario::Metric;

/// A number for a table: four decimals, or three significant digits when small.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x == 0.0 || (x.abs() >= 0.01 && x.abs() < 1e5) {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// A fraction as a percentage with two decimals.
pub fn percent(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else {
        format!("{:.2} %", 100.0 * x)
    }
}

/// A metric's value with its unit: mm for the static lengths, mm (or m from
/// 1 m) for the other lengths, mrad (or rad from 1 rad) for angles, % for the
/// relative errors; a thesis range's distance in its quantity's unit, bare.
pub fn value(metric: Metric, x: f64) -> String {
    let scaled = |small: &str, large: &str| {
        if x.is_nan() {
            "–".into()
        } else if x.abs() < 1.0 {
            format!("{:.2} {small}", 1000.0 * x)
        } else {
            format!("{x:.3} {large}")
        }
    };
    match metric {
        Metric::R1Max | Metric::R2Max | Metric::HeightMax => format!("{:.2} mm", 1000.0 * x),
        Metric::PositionRms
        | Metric::PositionMax
        | Metric::PositionFinal
        | Metric::R1Rms
        | Metric::R2Rms
        | Metric::GoalMiss => scaled("mm", "m"),
        Metric::HeadingRms
        | Metric::HeadingMax
        | Metric::HeadingFinal
        | Metric::PhiRms
        | Metric::GammaRms
        | Metric::GoalHeading
        | Metric::BetaMax => scaled("mrad", "rad"),
        Metric::HeadingChangeRelative
        | Metric::HeadingRateRelative
        | Metric::SpeedRelative
        | Metric::LandingRatioRelative
        | Metric::LandingRateRelative
        | Metric::TipGammaRelative
        | Metric::PositionFinalRelative
        | Metric::PathLengthRelative
        | Metric::TurningRadiusRelative
        | Metric::LoadRelativeMax => percent(x),
        Metric::ThesisRangeMax => number(x),
    }
}

/// A markdown table: the header, its rule, one line per row, and a blank line.
pub fn table(md: &mut String, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) {
    use std::fmt::Write as _;
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(header.len()));
    for row in rows {
        let _ = writeln!(md, "| {} |", row.join(" | "));
    }
    md.push('\n');
}
