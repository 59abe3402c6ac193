//! `monodrive sim` on a URDF that is not a monodrive: the passive runner's
//! physics (energy kept without dissipation, lost with it) and its log.

use monodrive::multibody::Settings;
use monodrive::robot::{load_urdf_file, LoadOptions};
use monodrive::run::simulate_passive;
use std::path::Path;

/// Standard gravity \[m/s²\], the pendulum's.
const G: f64 = 9.81;

fn pendulum(damping: Option<f64>, swing: f64) -> monodrive::robot::LoadedRobot {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fixed_base/world_root.urdf");
    let mut robot = load_urdf_file(&file, &LoadOptions::default()).unwrap();
    let dof = robot.joint("swing").unwrap().dof;
    let mut displacement = vec![0.0; robot.ndofs()];
    displacement[dof] = swing;
    robot.displace(&displacement);
    if let Some(d) = damping {
        robot.multibody_mut().damping_mut()[dof] = d;
    }
    robot
}

#[test]
fn a_passive_pendulum_keeps_its_energy_and_a_damped_one_loses_it() {
    // world_root.urdf's bob: 1 kg, its COM 0.5 m below the hinge, I = 0.002 kg·m².
    // Released at 0.5 rad it swings with T + V constant; its lowest kinetic
    // energy is 0 and its highest m·g·l·(1 − cos 0.5) = 0.5773 J.
    let settings = Settings::default();
    let run = simulate_passive(pendulum(None, 0.5), 4.0, &settings, G, 10).unwrap();
    let total: Vec<f64> = run.energy.iter().map(|[_, t, v]| t + v).collect();
    let drift = total
        .iter()
        .map(|e| (e - total[0]).abs())
        .fold(0.0, f64::max);
    let swing = G * 0.5 * (1.0 - 0.5f64.cos());
    assert!(
        drift < 0.01 * swing,
        "T + V drifts {drift:.2e} J of a {swing:.4} J swing"
    );
    let peak = run.energy.iter().map(|e| e[1]).fold(0.0, f64::max);
    assert!(
        (peak - swing).abs() < 0.01 * swing,
        "peak T {peak:.5} J, expected {swing:.5} J"
    );

    // Hinge damping 0.05 N·m·s/rad: the energy only goes down, and most of it goes.
    let run = simulate_passive(pendulum(Some(0.05), 0.5), 4.0, &settings, G, 10).unwrap();
    let total: Vec<f64> = run.energy.iter().map(|[_, t, v]| t + v).collect();
    assert!(
        total.windows(2).all(|w| w[1] <= w[0] + 1e-6 * swing),
        "damped energy rose"
    );
    assert!(
        total[0] - total.last().unwrap() > 0.5 * swing,
        "damping took too little"
    );
    assert_eq!(run.links.poses.len(), run.energy.len());
    assert_eq!(run.links.links.len(), 3);
}

#[test]
fn a_passive_panda_logs_its_collision_meshes_where_its_visual_meshes_are_missing() {
    // The Panda's visual COLLADA meshes are not in the repository; its
    // collision STLs are, so those are drawn, byte for byte, and the log says so.
    use monodrive::robot::Base;
    let others = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/others");
    let options = LoadOptions {
        base: Base::Fixed,
        package_path: vec![others.clone()],
        urdf_dir: Some(others.clone()),
        ..LoadOptions::default()
    };
    let file = others.join("panda.urdf");
    let robot = load_urdf_file(&file, &options).unwrap();
    let settings = Settings::default();
    let run = simulate_passive(robot, 0.2, &settings, G, 10).unwrap();
    let log = std::env::temp_dir().join(format!("monodrive-panda-{}.mcap", std::process::id()));
    let urdf = std::fs::read_to_string(&file).unwrap();
    monodrive::recording::write_passive(&log, &urdf, "panda.urdf", &options, &settings, &run)
        .unwrap();
    let bytes = std::fs::read(&log).unwrap();
    let (mut models, mut notes) = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let decoded =
            monodrive::recording::inspect::decode(schema, &m.channel.message_encoding, &m.data)
                .unwrap()
                .unwrap();
        match m.channel.topic.as_str() {
            "/multibody/scene" => models.push(decoded),
            "/log" => notes.push(
                decoded
                    .get_field_by_name("message")
                    .unwrap()
                    .as_str()
                    .unwrap()
                    .to_string(),
            ),
            _ => {}
        }
    }
    let entities = models[0].get_field_by_name("entities").unwrap();
    let link0 = entities.as_list().unwrap()[0].as_message().unwrap().clone();
    let model = link0
        .get_field_by_name("models")
        .unwrap()
        .as_list()
        .unwrap()[0]
        .as_message()
        .unwrap()
        .clone();
    assert_eq!(
        model.get_field_by_name("media_type").unwrap().as_str(),
        Some("model/stl")
    );
    let stl = std::fs::read(
        others.join("example-robot-data/robots/panda_description/meshes/collision/link0.stl"),
    )
    .unwrap();
    assert_eq!(
        model
            .get_field_by_name("data")
            .unwrap()
            .as_bytes()
            .unwrap()
            .as_ref(),
        &stl[..]
    );
    assert!(
        notes
            .iter()
            .any(|n| n.contains("\"panda_link0\" is drawn from its collision geometry")),
        "{notes:?}"
    );
    assert_eq!(
        run.links.poses[0][1][2], 0.333,
        "panda_link1 starts 0.333 m up"
    );
    std::fs::remove_file(&log).unwrap();
}
