//! The `monodrive` binary: exit codes and messages on good and bad input.

use std::process::Command;

fn monodrive(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn urdf_prints_the_committed_robot() {
    let (ok, stdout, _) = monodrive(&["urdf"]);
    assert!(ok);
    assert_eq!(
        stdout,
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robot/monodrive.urdf"))
            .unwrap()
    );
    let (ok, twelve, _) = monodrive(&["urdf", "--set", "feet=12"]);
    assert!(ok && twelve.contains("foot_1_11_slide") && !twelve.contains("foot_1_12_slide"));
}

#[test]
fn urdf_check_reports_the_default_robot() {
    let (ok, stdout, _) = monodrive(&["urdf", "check", "robot/monodrive.urdf", "--json"]);
    assert!(ok);
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["bodies"], 37);
    assert_eq!(report["dofs"], 40);
    assert_eq!(report["couplings"].as_array().unwrap().len(), 30);
    assert!((report["total_mass"].as_f64().unwrap() - 4.0).abs() < 1e-12);
}

#[test]
fn bad_input_exits_non_zero_with_a_message() {
    let cases: [(&[&str], &str); 8] = [
        (
            &["sim", "--set", "k=10", "--duration", "0.1"],
            "the robot cannot stand: at d = 0 m",
        ),
        (&["urdf", "check", "tests/data/bad/loop.urdf"], "loop.urdf"),
        (&["urdf", "check", "tests/data/none.urdf"], "none.urdf"),
        (&["urdf", "--set", "k=-1"], "parameter k = -1"),
        (
            &["sim", "--d", "0.5", "--duration", "0.1"],
            "parameter d = 0.5: expected |d| ≤ the carriage travel 0.3 m",
        ),
        (
            &["sim", "--w", "0", "--duration", "0.1"],
            "parameter w = 0: expected a finite number > 0",
        ),
        (
            &["sim", "--dt", "0.1", "--duration", "0.1"],
            "parameter dt = 0.1: expected a time step in (0, 0.01] s",
        ),
        (
            &[
                "sim",
                "--urdf",
                "tests/data/bad/good.urdf",
                "--duration",
                "0.1",
            ],
            "not a monodrive robot",
        ),
    ];
    for (args, expected) in cases {
        let (ok, _, stderr) = monodrive(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
}
