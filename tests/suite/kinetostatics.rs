//! Thesis ch. 3 kinetostatics: eq. 3.1–3.5, their linearisation, the
//! figures 3.2–3.5 and the steering kinematics of 3.2.

use monodrive::params::Params;
use monodrive::reduced::kinetostatic::{Kinetostatic, Stance};
use monodrive::reduced::steering::Steering;
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, Description};
use std::f64::consts::FRAC_PI_2;

/// The kinetostatic model of the default robot, read back from its URDF.
fn thesis() -> Kinetostatic {
    let p = Params::default();
    let d = Description::from_urdf(&generate_urdf(&p), "<generated>").unwrap();
    Kinetostatic::from_description(&d, p.g)
}

/// (d, γ, [r1, r2, β, R1, R2]) of eq. 3.1–3.5 at Table 3.1 (M1 = M2 = 2 kg,
/// ls = 0.6 m, k = 250 N/m, r0 = 0.15 m, lp = 0.07 m, g = 9.81 m/s²), worked
/// out apart from the library: 3.2–3.4 give r1, r2 and R1 from (β, R2), 3.5
/// is then a quadratic in R2 and 3.1 a root in β, both found by 200 bisections.
const TABLE_3_1_SOLUTIONS: [(f64, f64, [f64; 5]); 6] = [
    (0.0, 0.0, [0.07152, 0.07152, 0.0, 19.62, 19.62]),
    (
        0.15,
        0.0,
        [
            0.09182405800833576,
            0.05156803309165876,
            0.06699297182424152,
            14.57668376895635,
            24.663316231043652,
        ],
    ),
    (
        0.3,
        0.0,
        [
            0.11168108757372436,
            0.032701332844235834,
            0.13088045428014866,
            9.662366730324045,
            29.577633269675957,
        ],
    ),
    (
        -0.3,
        0.0,
        [
            0.03270133284423585,
            0.11168108757372436,
            -0.13088045428014866,
            29.577633269675953,
            9.662366730324049,
        ],
    ),
    (
        0.3,
        0.7,
        [
            0.11196324138759031,
            0.032437559942144534,
            0.1317747294810388,
            9.592352792985068,
            29.647647207014934,
        ],
    ),
    (
        -0.2,
        -1.2,
        [
            0.044613774809273046,
            0.09906870275327101,
            -0.09051024419927137,
            26.454842758518765,
            12.785157241481237,
        ],
    ),
];

#[test]
fn the_default_robot_is_table_3_1_to_1e_9() {
    let k = thesis();
    // Each quantity relative to its own scale: r0 for radii, 1 rad, the weight.
    let scale = [0.15, 0.15, 1.0, 39.24, 39.24];
    for (d, gamma, want) in TABLE_3_1_SOLUTIONS {
        let e = k.solve(d, gamma, Stance::OneFoot).unwrap();
        let got = [e.r1, e.r2, e.beta, e.load1, e.load2];
        for i in 0..5 {
            let rel = (got[i] - want[i]).abs() / scale[i];
            assert!(rel < 1e-9, "d = {d}, γ = {gamma}: {got:?} against {want:?}");
        }
    }
}

fn gammas(n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| -FRAC_PI_2 + std::f64::consts::PI * i as f64 / n as f64)
}

/// (min, max) of f over γ ∈ [−π/2, π/2].
fn range_over_gamma(f: impl Fn(f64) -> f64) -> (f64, f64) {
    gammas(180)
        .map(f)
        .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

#[test]
fn fig_3_4_wheel_radius_over_gamma_at_d_minus_0_3() {
    let k = thesis();
    let (lo, hi) = range_over_gamma(|g| k.solve(-0.3, g, Stance::OneFoot).unwrap().r2);
    println!(
        "Fig. 3.4: r2 ∈ [{lo:.5}, {hi:.5}] m, {:.2} %",
        100.0 * (hi - lo) / hi
    );
    // Thesis: 0.1115–0.1129 m, 1.2 %. The upper end agrees to 0.1 mm; the
    // lower end (γ = 0) is 0.1117: eq. 3.1–3.5 solved exactly give 0.2 mm more.
    assert!((hi - 0.1129).abs() < 1e-4, "largest r2 {hi}");
    assert!((lo - 0.1115).abs() < 3e-4, "smallest r2 {lo}");
    assert!(
        (lo - k.solve(-0.3, 0.0, Stance::OneFoot).unwrap().r2).abs() < 1e-12,
        "smallest at γ = 0"
    );
    let spread = (hi - lo) / hi;
    assert!((0.009..0.013).contains(&spread), "variation {spread}");
}

#[test]
fn fig_3_5_shaft_height_over_gamma_and_d() {
    let k = thesis();
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for i in 0..=6 {
        let d = -0.3 + 0.1 * f64::from(i);
        let (l, h) =
            range_over_gamma(|g| k.solve(d, g, Stance::OneFoot).unwrap().shaft_height(k.ls));
        lo = lo.min(l);
        hi = hi.max(h);
        // The curves for ±d overlap (the thesis' remark on symmetry).
        let (l2, h2) =
            range_over_gamma(|g| k.solve(-d, g, Stance::OneFoot).unwrap().shaft_height(k.ls));
        assert!((l - l2).abs() < 1e-12 && (h - h2).abs() < 1e-12);
    }
    println!(
        "Fig. 3.5: height ∈ [{lo:.6}, {hi:.6}] m, {:.3} %",
        100.0 * (hi - lo) / lo
    );
    // Thesis: 0.07152–0.071575 m, 0.08 %: h = (r1 + r2)/2·cos β reproduces it
    // (the mean radius (r1 + r2)/2 alone would reach 0.07219 m).
    assert!(
        (lo - k.c2()).abs() < 1e-9,
        "lowest height {lo} is c2 at d = 0"
    );
    assert!((hi - 0.071575).abs() < 5e-6, "highest height {hi}");
}

#[test]
fn fig_3_2_radii_are_nearly_linear_in_d_and_derived_c1_is_their_slope() {
    let k = thesis();
    let exact = |d: f64| k.solve(d, 0.0, Stance::OneFoot).unwrap();
    let ds: Vec<f64> = (0..=60).map(|i| -0.3 + 0.01 * f64::from(i)).collect();
    // Chord through the ends: the largest departure from it, against the swing.
    let (a, b) = (exact(-0.3).r1, exact(0.3).r1);
    let bow = ds
        .iter()
        .map(|&d| (exact(d).r1 - (a + (b - a) * (d + 0.3) / 0.6)).abs())
        .fold(0.0, f64::max);
    println!("Fig. 3.2: r1 from {a:.5} to {b:.5} m, largest departure from the chord {bow:.2e} m");
    // 0.9 mm over a 79 mm swing: 1.1 % — linear to the eye, as Fig. 3.2 says.
    assert!(bow / (b - a) < 0.015, "r1(d) bows by {bow} m");
    let slope = (exact(1e-4).r1 - exact(-1e-4).r1) / 2e-4;
    let derived = k.linear(Variant::Derived).unwrap();
    assert!(
        (slope - derived.c1).abs() / derived.c1 < 1e-4,
        "slope {slope} vs c1 {}",
        derived.c1
    );
    let worst = ds
        .iter()
        .map(|&d| (exact(d).r1 - derived.radii(d).0).abs())
        .fold(0.0, f64::max);
    println!("derived linearisation: worst |r1 − (c2 + c1·d)| = {worst:.2e} m");
    // The tangent at d = 0 undershoots the small wheel at |d| = 0.3 by 1.7 mm (5 %).
    assert!(worst < 2e-3);
    // Its error is the curvature of r1(d), second order: halving d quarters
    // the even part of the error (the odd part starts at d³).
    let error = |d: f64| exact(d).r1 - derived.radii(d).0 + exact(-d).r1 - derived.radii(-d).0;
    let ratio = error(0.02) / error(0.01);
    assert!(
        (ratio - 4.0).abs() < 0.1,
        "error ratio {ratio} for d halved"
    );
    // As printed c1 is a length: r1(0.3) = c2 + 0.0333·0.3 = 0.0815 m, far from the 0.1117 solved.
    let printed = k.linear(Variant::AsPrinted).unwrap();
    assert!((printed.radii(0.3).0 - exact(0.3).r1).abs() > 0.02);
}

#[test]
fn residuals_vanish_and_the_solution_is_symmetric_over_a_grid() {
    let k = thesis();
    let stances = [
        Stance::OneFoot,
        Stance::TwoFeet {
            feet: 16,
            foot_radius: 0.0015,
        },
    ];
    for stance in stances {
        for i in 0..=12 {
            let d = -0.3 + 0.05 * f64::from(i);
            for g in gammas(24) {
                let e = k.solve(d, g, stance).unwrap();
                let res = k.residuals(d, g, stance, [e.r1, e.r2, e.beta, e.load1, e.load2]);
                let worst = res.iter().fold(0.0f64, |m, r| m.max(r.abs()));
                assert!(
                    worst < 1e-12,
                    "residual {worst:e} at d = {d}, γ = {g}, {stance:?}"
                );
                let mirror = k.solve(-d, g, stance).unwrap();
                assert!(
                    (e.r1 - mirror.r2).abs() < 1e-12,
                    "r1(d) = {} vs r2(−d) = {}",
                    e.r1,
                    mirror.r2
                );
                assert!((e.beta + mirror.beta).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn a_wheel_that_would_collapse_is_an_error_not_a_number() {
    let soft = Kinetostatic {
        k: 120.0,
        ..thesis()
    };
    let err = soft.solve(0.3, 0.0, Stance::OneFoot).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("wheel 2") && text.contains("no equilibrium"),
        "{text}"
    );
}

#[test]
fn steering_derived_is_the_rolling_cone_and_printed_is_inconsistent() {
    let k = thesis();
    let derived = Steering::new(&k, Variant::Derived).unwrap();
    let printed = Steering::new(&k, Variant::AsPrinted).unwrap();
    let d = 0.3;
    let (r1, r2) = derived.linear.radii(d);
    let beta = ((r1 - r2) / k.ls).atan();
    // Cone: θ̇ = φ̇·sin β, v = φ̇·cos²β·(r1 + r2)/2, R = v/θ̇.
    assert!((derived.heading_rate(d).value - beta.sin()).abs() < 1e-15);
    assert!((derived.speed(d).value - beta.cos().powi(2) * (r1 + r2) / 2.0).abs() < 1e-15);
    let (kappa_small, rho_small, radius_small) = derived.small_angle(d);
    let radius = derived.turning_radius(d);
    assert!(
        (radius - radius_small * beta.cos()).abs() < 1e-12,
        "R = small-angle R·cos β"
    );
    println!(
        "cone vs small angle at d = {d}: θ̇/φ̇ {:.5} vs {kappa_small:.5}, v/φ̇ {:.5} vs {rho_small:.5}, R {radius:.4} vs {radius_small:.4} m",
        derived.heading_rate(d).value,
        derived.speed(d).value
    );
    // The slopes are the derivatives (used by the constraint accelerations).
    for s in [derived, printed] {
        let h = 1e-6;
        let fd = (s.heading_rate(d + h).value - s.heading_rate(d - h).value) / (2.0 * h);
        assert!((fd - s.heading_rate(d).slope).abs() < 1e-8);
        let fd = (s.speed(d + h).value - s.speed(d - h).value) / (2.0 * h);
        assert!((fd - s.speed(d).slope).abs() < 1e-8);
    }
    // As printed, R = (ls/2)·c2/(c1·d) but θ̇ = c1·d·φ̇ circles at c2/(c1·d): off by ls/2.
    let circled = printed.speed(d).value / printed.heading_rate(d).value;
    assert!((printed.turning_radius(d) / circled - k.ls / 2.0).abs() < 1e-12);
}

#[test]
fn the_calibrated_variant_is_derived_on_the_radii_it_is_given() {
    use monodrive::reduced::kinetostatic::{Linear, NoEquilibrium};
    use monodrive::reduced::steering::Steering;
    use monodrive::reduced::Variant;
    let plain = thesis();
    assert!(matches!(
        plain.linear(Variant::Calibrated),
        Err(NoEquilibrium::NotCalibrated)
    ));
    let fitted = Linear {
        c1: 0.12,
        c2: 0.072,
    };
    let kin = Kinetostatic {
        calibrated: Some(fitted),
        ..thesis()
    };
    let calibrated = Steering::new(&kin, Variant::Calibrated).unwrap();
    let derived = Steering::new(&kin, Variant::Derived).unwrap();
    assert_eq!(calibrated.linear, fitted);
    // The rolling cone of thesis 3.2 on the fitted radii, by hand:
    // R = (ls/2)·(r1 + r2)/(r1 − r2)·cos β, tan β = (r1 − r2)/ls.
    let d = 0.3;
    let (r1, r2) = (fitted.c2 + fitted.c1 * d, fitted.c2 - fitted.c1 * d);
    let beta = ((r1 - r2) / kin.ls).atan();
    let by_hand = kin.ls / 2.0 * (r1 + r2) / (r1 - r2) * beta.cos();
    assert!((calibrated.turning_radius(d).abs() / by_hand - 1.0).abs() < 1e-12);
    assert!(calibrated.turning_radius(d).abs() > derived.turning_radius(d).abs());
}
