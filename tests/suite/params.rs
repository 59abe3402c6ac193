//! Robot parameters: defaults, TOML, `--set`, and rejected values.

use monodrive::params::Params;
use std::path::Path;

#[test]
fn defaults_are_table_3_1() {
    let p = Params::default();
    assert_eq!(
        (p.m1, p.m2, p.ls, p.k, p.r0, p.lp),
        (2.0, 2.0, 0.6, 250.0, 0.15, 0.07)
    );
    p.validate().unwrap();
}

#[test]
fn set_and_toml_use_the_same_names() {
    let mut p = Params::default();
    p.set("feet=12").unwrap();
    p.set("friction = 0").unwrap();
    assert_eq!((p.feet, p.friction), (12, 0.0));
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/params/good.toml");
    let q = Params::from_toml_file(&file).unwrap();
    assert_eq!((q.feet, q.k), (12, 300.0));
}

#[test]
fn bad_values_name_the_parameter_value_and_range() {
    let cases = [
        ("m1=0", "parameter m1 = 0: expected a finite number > 0"),
        ("k=-250", "parameter k = -250: expected a finite number > 0"),
        ("feet=2", "parameter feet = 2: expected a finite number ≥ 3"),
        ("lp=nan", "parameter lp = NaN"),
        ("r0=inf", "parameter r0 = inf"),
        (
            "carriage_travel=0.5",
            "parameter carriage_travel = 0.5: expected at most ls/2 = 0.3 m",
        ),
        (
            "frame_mass=3",
            "parameter m1 = 2: expected more than the hubs, feet and frame it contains",
        ),
        (
            "frame_offset=-0.1",
            "parameter frame_offset = -0.1: expected a finite number ≥ 0",
        ),
    ];
    for (set, expected) in cases {
        let mut p = Params::default();
        p.set(set).unwrap();
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains(expected), "{set}: {e}");
    }
    let mut p = Params::default();
    let e = p.set("mass=3").unwrap_err().to_string();
    assert!(
        e.contains("unknown parameter \"mass\"") && e.contains("m1"),
        "{e}"
    );
    let e = p.set("feet=3.5").unwrap_err().to_string();
    assert!(e.contains("whole number"), "{e}");
    let e = p.set("k").unwrap_err().to_string();
    assert!(e.contains("NAME=VALUE"), "{e}");
}

#[test]
fn bad_toml_files_name_file_line_and_field() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/params");
    let cases = [
        ("unknown_field.toml", "unknown field `stiffness`"),
        ("wrong_type.toml", "feet"),
        ("out_of_range.toml", "parameter k = -1"),
    ];
    for (file, expected) in cases {
        let e = Params::from_toml_file(&dir.join(file))
            .unwrap_err()
            .to_string();
        assert!(e.contains(file) && e.contains(expected), "{file}: {e}");
    }
}
