//! The URDF generator and the general loader: the committed robot,
//! the mass audit, URDFs written by others, and every bad URDF we reject.

use monodrive::params::Params;
use monodrive::robot::{
    generate_urdf, load_urdf_file, load_urdf_str, Base, CheckReport, Description, LoadOptions,
};
use monodrive::Error;
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn committed_robot_is_the_generators_output() {
    let committed =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/monodrive.urdf"))
            .unwrap();
    assert!(committed == generate_urdf(&Params::default()), "robot/monodrive.urdf is stale: regenerate it with `cargo run -- urdf > robot/monodrive.urdf`");
}

#[test]
fn mass_audit_bodies_equal_the_urdf_inertials() {
    let p = Params::default();
    let robot = load_urdf_str(&generate_urdf(&p), "<generated>", &LoadOptions::default()).unwrap();
    let mut total = 0.0;
    for link in &robot.links {
        let body = &robot.world.bodies[link.body];
        let props = body.mass_properties().local_mprops;
        total += body.mass();
        assert!(
            (body.mass() - link.mass).abs() <= 1e-9 * link.mass,
            "{}: mass {} vs {}",
            link.name,
            body.mass(),
            link.mass
        );
        assert!(
            (props.local_com - link.com).length() <= 1e-9 * (1.0 + link.com.length()),
            "{}: COM",
            link.name
        );
    }
    assert_inertias_are_the_urdfs(&robot, "monodrive");
    let expected = p.m1 + p.m2;
    assert!(
        (total - expected).abs() <= 1e-9 * expected,
        "total mass {total} vs M1 + M2 = {expected}"
    );
    let d = Description::from_loaded(&robot, "<generated>").unwrap();
    assert!(
        (d.m1 - p.m1).abs() < 1e-12 && (d.m2 - p.m2).abs() < 1e-12,
        "M1 = {}, M2 = {}",
        d.m1,
        d.m2
    );
    assert!(
        (d.lp - p.lp).abs() < 1e-12,
        "pendulum COM at {} from the axis, lp = {}",
        d.lp,
        p.lp
    );
    assert!((d.ls - p.ls).abs() < 1e-12 && d.k == p.k && d.r0 == p.r0 && d.feet == p.feet);
    assert_eq!(robot.couplings.len(), 2 * (p.feet as usize - 1));
    assert_eq!(robot.springs.len(), 2);
    // 6 floating + motor + carriage + 2N feet.
    assert_eq!(robot.ndofs(), 8 + 2 * p.feet as usize);
}

#[test]
fn inertial_origin_rpy_rotates_the_tensor() {
    // A box inertia diag(1, 2, 3) turned by yaw π/2 is diag(2, 1, 3).
    let urdf = r#"<robot name="r"><link name="a"><inertial><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link></robot>"#;
    let robot = load_urdf_str(urdf, "<rpy>", &LoadOptions::default()).unwrap();
    let i = robot.links[0].inertia;
    for (got, want) in [
        (i[0][0], 2.0),
        (i[1][1], 1.0),
        (i[2][2], 3.0),
        (i[0][1], 0.0),
    ] {
        assert!((got - want).abs() < 1e-12, "{i:?}");
    }
    let body = &robot.world.bodies[robot.links[0].body];
    let m = body
        .mass_properties()
        .local_mprops
        .reconstruct_inertia_matrix()
        .to_cols_array_2d();
    assert!(
        (m[0][0] - 2.0).abs() < 1e-9 && (m[1][1] - 1.0).abs() < 1e-9,
        "{m:?}"
    );
}

#[test]
fn urdfs_written_by_others_load() {
    // Totals summed independently from the files' <mass> elements.
    let cases = [
        ("others/panda.urdf", 13, 17.451901, 1),
        ("others/double_pendulum.urdf", 3, 0.701, 0),
    ];
    for (file, links, mass, couplings) in cases {
        let options = LoadOptions {
            base: Base::Fixed,
            package_path: vec![data("others")],
            ..LoadOptions::default()
        };
        let robot = load_urdf_file(&data(file), &options).unwrap_or_else(|e| panic!("{file}: {e}"));
        let report = CheckReport::new(&robot);
        assert_eq!(report.bodies, links, "{file}");
        assert!(
            (report.total_mass - mass).abs() < 1e-9,
            "{file}: {} kg",
            report.total_mass
        );
        assert_eq!(report.couplings.len(), couplings, "{file}");
    }
    let panda = load_urdf_file(
        &data("others/panda.urdf"),
        &LoadOptions {
            base: Base::Fixed,
            package_path: vec![data("others")],
            ..LoadOptions::default()
        },
    )
    .unwrap();
    // 7 arm joints + 2 fingers.
    assert_eq!(panda.ndofs(), 9);
}

#[test]
fn bullet3s_massless_and_world_rooted_urdfs_load_on_a_fixed_base() {
    // pybullet_data 3.2.7's cartpole.urdf (a massless `slideBar` root) and
    // pendulum5.urdf (a root named `world`); masses summed from their files.
    for (file, dofs, mass) in [("cartpole.urdf", 2, 1.1), ("pendulum5.urdf", 5, 9.64)] {
        let robot = load_urdf_file(&data("others/bullet3").join(file), &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let report = CheckReport::new(&robot);
        assert!(report.fixed_base, "{file}");
        assert_eq!(report.dofs, dofs, "{file}");
        assert!(
            (report.total_mass - mass).abs() < 1e-9,
            "{file}: {}",
            report.total_mass
        );
    }
}

#[test]
fn a_loaded_spring_obeys_hookes_law() {
    // good.urdf: a 0.1 kg finger on a slide with k = 100 N/m, rest 0.02, on a
    // fixed base, pulled along the slide by gravity turned onto its axis:
    // at rest q = 0.02 + m·g/k (the implicit joint spring is exact in statics).
    let mut robot = load_urdf_file(
        &data("bad/good.urdf"),
        &LoadOptions {
            base: Base::Fixed,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    robot.world.gravity = rapier3d_f64::math::Vector::new(9.81, 0.0, 0.0);
    robot.world.integration_parameters.dt = 1e-3;
    // Lock the shoulder by damping it heavily: then only the slide moves.
    let shoulder = robot.joint("shoulder").unwrap().dof;
    robot.multibody_mut().damping_mut()[shoulder] = 1e9;
    let slide = robot.joint("slide").unwrap().clone();
    robot.multibody_mut().damping_mut()[slide.dof] = 2.0;
    for _ in 0..20000 {
        robot.world.step();
    }
    let q = robot.joint_position(&slide);
    let expected = 0.02 + 0.1 * 9.81 / 100.0;
    assert!(
        (q - expected).abs() < 1e-9 * expected,
        "slide at {q}, Hooke gives {expected}"
    );
}

fn load_error(file: &str) -> String {
    match load_urdf_file(&data(file), &LoadOptions::default()) {
        Ok(_) => panic!("{file} loaded but should not"),
        Err(e @ Error::Urdf { .. }) => e.to_string(),
        Err(e) => panic!("{file}: unexpected error kind {e}"),
    }
}

#[test]
fn bad_urdfs_are_rejected_with_file_element_and_expectation() {
    let cases = [
        ("malformed.urdf", "malformed XML"),
        (
            "missing_link.urdf",
            "<joint> \"slide\": its child link \"thumb\" does not exist",
        ),
        ("loop.urdf", "expected a tree"),
        ("two_roots.urdf", "2 root links (base, stray)"),
        (
            "zero_mass.urdf",
            "<link> \"arm\": moves on Revolute joint \"shoulder\" but has no mass",
        ),
        (
            "negative_mass.urdf",
            "<link> \"arm\": <mass value=-0.5>: expected a mass ≥ 0 kg",
        ),
        (
            "bad_inertia.urdf",
            "<link> \"arm\": <inertia ixx=0.002 ixy=0.01",
        ),
        (
            "mimic_missing.urdf",
            "<joint> \"slide\": <mimic> names joint \"elbow\", which does not exist",
        ),
        (
            "mimic_self.urdf",
            "<joint> \"slide\": <mimic> names the joint itself",
        ),
        (
            "spring_missing.urdf",
            "<gazebo> \"wrist\": springStiffness refers to joint \"wrist\", which does not exist",
        ),
        (
            "nan.urdf",
            "<joint> \"shoulder\": <origin> or <axis> has a non-finite number",
        ),
        (
            "inf_mass.urdf",
            "<link> \"arm\": <inertial> has a non-finite number",
        ),
        (
            "triangle_inertia.urdf",
            "break the triangle inequality (a + b ≥ c)",
        ),
        (
            "negative_effort.urdf",
            "<joint> \"shoulder\": <limit effort=-10 velocity=1>: expected limits ≥ 0",
        ),
        ("huge_mass.urdf", "<link> \"arm\": <inertial> has a mass beyond 1e6 kg"),
        (
            "mimic_huge.urdf",
            "<joint> \"slide\": <mimic multiplier=1e308 offset=0e0>: expected a finite multiplier within ±1e6",
        ),
        (
            "mimic_on_floating.urdf",
            "<joint> \"slide\": has a <mimic> but is a Floating joint; expected a 1-DoF joint",
        ),
        ("deep.urdf", "deep.urdf:8: XML: elements nested more than 64 deep"),
        (
            "many_attributes.urdf",
            "many_attributes.urdf:5: XML: an element with more than 256 attributes",
        ),
        (
            "prismatic_no_limit.urdf",
            "prismatic_no_limit.urdf:7: <joint> \"slide\": a prismatic joint without <limit>",
        ),
        (
            "xmlns_prefix.urdf",
            "xmlns_prefix.urdf:2: <robot>: declares the reserved prefix xmlns",
        ),
    ];
    for (file, expected) in cases {
        let message = load_error(&format!("bad/{file}"));
        assert!(
            message.contains(file),
            "{file}: the message names the file: {message}"
        );
        assert!(
            message.contains(expected),
            "{file}: expected {expected:?} in {message:?}"
        );
    }
    // Located errors carry the line of the element.
    assert!(
        load_error("bad/missing_link.urdf").contains("missing_link.urdf:"),
        "line number"
    );
}

#[test]
fn a_urdf_that_is_not_a_monodrive_is_named() {
    let robot = load_urdf_file(&data("bad/good.urdf"), &LoadOptions::default()).unwrap();
    let e = Description::from_loaded(&robot, "good.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("good.urdf") && e.contains("motor"), "{e}");
}

#[test]
fn links_of_the_robot_touch_the_world_only() {
    // At the zero configuration every foot of a wheel sits at its hub, so each ball
    // overlaps its neighbours: with self-contacts these would be contact pairs.
    let mut robot = load_urdf_str(
        &generate_urdf(&Params::default()),
        "<generated>",
        &LoadOptions::default(),
    )
    .unwrap();
    let feet = robot.world.colliders.len();
    assert!(feet >= 32, "{feet} colliders");
    robot.world.gravity = rapier3d_f64::math::Vector::ZERO;
    robot.world.step();
    let touching = robot
        .world
        .narrow_phase
        .contact_pairs()
        .filter(|pair| pair.has_any_active_contact())
        .count();
    assert_eq!(touching, 0, "feet of one wheel touch each other");
}

#[test]
fn third_party_links_keep_their_urdf_inertia() {
    // The Panda's fingers have two equal moments and collision boxes beside their
    // origin: the case that Rapier's collider sum used to scramble (vendor/PATCHES.md).
    for name in ["panda.urdf", "double_pendulum.urdf"] {
        let options = LoadOptions {
            base: Base::Fixed,
            package_path: vec![data("others")],
            ..LoadOptions::default()
        };
        let robot = load_urdf_file(&data("others").join(name), &options).unwrap();
        assert_inertias_are_the_urdfs(&robot, name);
    }
}

/// Every link with mass has, as its body's inertia, its URDF `<inertial>` tensor (to 1e-9).
fn assert_inertias_are_the_urdfs(robot: &monodrive::robot::LoadedRobot, what: &str) {
    for link in robot.links.iter().filter(|l| l.mass > 0.0) {
        let props = robot.world.bodies[link.body].mass_properties().local_mprops;
        let inertia = props.reconstruct_inertia_matrix().to_cols_array_2d();
        let scale = (0..3).map(|a| link.inertia[a][a].abs()).fold(0.0, f64::max);
        for a in 0..3 {
            for b in 0..3 {
                assert!(
                    (inertia[b][a] - link.inertia[a][b]).abs() <= 1e-9 * scale,
                    "{what} {}: I[{a}][{b}] {} vs {}",
                    link.name,
                    inertia[b][a],
                    link.inertia[a][b]
                );
            }
        }
    }
}

#[test]
fn oversized_urdfs_are_refused_before_they_are_built() {
    let refusal = |text: &str, file: &str| {
        load_urdf_str(text, file, &LoadOptions::default())
            .err()
            .unwrap_or_else(|| panic!("{file} was loaded"))
            .to_string()
    };
    // 20,000 levels deep (250 KB) overflowed the XML parser's stack.
    let deep = format!(
        "<robot name=\"deep\">{}{}</robot>",
        "<a>".repeat(20_000),
        "</a>".repeat(20_000)
    );
    let e = refusal(&deep, "deep.urdf");
    assert!(e.contains("nested more than 64 deep"), "{e}");
    // 200,000 attributes on one tag (1.4 MB) took minutes in roxmltree's
    // duplicate check: refused by the linear pre-scan.
    let attributes: Vec<String> = (0..200_000).map(|i| format!("a{i}=\"1\"")).collect();
    let many = format!(
        "<robot name=\"m\"><link name=\"a\" {}/></robot>",
        attributes.join(" ")
    );
    let e = refusal(&many, "many.urdf");
    assert!(e.contains("more than 256 attributes"), "{e}");
    // Beyond the size bound, refused without parsing.
    let huge = format!("<robot name=\"huge\">{}</robot>", " ".repeat(65 << 20));
    let e = refusal(&huge, "huge.urdf");
    assert!(
        e.contains("expected a URDF of at most 67108864 bytes"),
        "{e}"
    );
    // A 1,001-link chain.
    let mut chain = String::from("<robot name=\"chain\">");
    for i in 0..1001 {
        chain += &format!("<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>");
        if i > 0 {
            chain += &format!("<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>", i - 1);
        }
    }
    chain += "</robot>";
    let e = refusal(&chain, "chain.urdf");
    assert!(e.contains("has 1001 links; expected at most 1000"), "{e}");
    // A robot known to be that large, by name.
    let large = LoadOptions {
        base: Base::Fixed,
        allow_large: true,
        ..LoadOptions::default()
    };
    let robot = load_urdf_str(&chain, "chain.urdf", &large).unwrap();
    assert_eq!(robot.links.len(), 1001);
}

/// The fixed-base conventions of ROS and PyBullet: a root with no
/// mass, or one named `world`, is fixed; `Base::Floating` refuses a massless
/// root by name. On its fixed mount the `world`-rooted pendulum swings with
/// the period of a compound pendulum, 2π·√((I + m·l²)/(m·g·l)).
#[test]
fn a_massless_or_world_root_is_a_fixed_base() {
    let load = |name: &str, base: Base| {
        let path = data("fixed_base").join(name);
        let options = LoadOptions {
            base,
            package_path: vec![data("others")],
            ..LoadOptions::default()
        };
        load_urdf_file(&path, &options)
    };
    let cartpole = load("massless_root.urdf", Base::Conventional).unwrap();
    let report = CheckReport::new(&cartpole);
    assert!(report.fixed_base);
    assert_eq!(report.dofs, 2, "the cart's slide and the pole's hinge only");
    let Err(error) = load("massless_root.urdf", Base::Floating) else {
        panic!("a massless floating base loaded");
    };
    let message = error.to_string();
    assert!(
        message.contains("\"rail\"") && message.contains("floating base"),
        "{message}"
    );
    assert!(
        !CheckReport::new(&load("../others/panda.urdf", Base::Conventional).unwrap()).fixed_base
    );

    let mut pendulum = load("world_root.urdf", Base::Conventional).unwrap();
    assert!(CheckReport::new(&pendulum).fixed_base);
    let swing = pendulum.joint("swing").unwrap().clone();
    let mut disp = vec![0.0; pendulum.ndofs()];
    disp[swing.dof] = 0.05;
    pendulum.displace(&disp);
    pendulum.world.gravity = rapier3d_f64::math::Vector::new(0.0, 0.0, -9.81);
    pendulum.world.integration_parameters.dt = 1e-4;
    let (mut crossings, mut last) = (Vec::new(), 0.05);
    for step in 1..=40_000 {
        pendulum.world.step();
        let angle = pendulum.joint_position(&swing);
        if last > 0.0 && angle <= 0.0 {
            crossings.push(step as f64 * 1e-4);
        }
        last = angle;
    }
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let (m, l, i): (f64, f64, f64) = (1.0, 0.5, 0.002);
    let expected = std::f64::consts::TAU * ((i + m * l * l) / (m * 9.81 * l)).sqrt();
    assert!(
        (period / expected - 1.0).abs() < 2e-3,
        "period {period} against {expected}"
    );
}

/// The principal moments of `link`'s body as Rapier holds them, smallest first.
fn principal_moments(robot: &monodrive::robot::LoadedRobot, link: &str) -> [f64; 3] {
    let body = &robot.world.bodies[robot.links[robot.link(link).unwrap()].body];
    let i = body.mass_properties().local_mprops.principal_inertia();
    let mut m = [i.x, i.y, i.z];
    m.sort_by(f64::total_cmp);
    m
}

#[test]
fn inertias_that_break_the_triangle_inequality_load_balanced_with_the_flag() {
    let xarm = data("others/bullet3/xarm6_link2_link3.urdf");
    let e = load_urdf_file(&xarm, &LoadOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("\"link2\"") && e.contains("--balance-inertia"),
        "the error names the link and the flag: {e}"
    );
    let balanced = LoadOptions {
        balance_inertia: true,
        ..LoadOptions::default()
    };
    let robot = load_urdf_file(&xarm, &balanced).unwrap();
    // bullet3's numbers: link2 misses a + b ≥ c by 0.74 %, link3 by 15.6 %.
    for (link, original, scale) in [
        ("link2", [3.057919e-3, 2.364357e-2, 2.689966e-2], 1.007421),
        ("link3", [2.023067e-3, 4.299743e-3, 7.306200e-3], 1.155531),
    ] {
        let [a, b, c] = principal_moments(&robot, link);
        let close = |x: f64, y: f64, tol: f64| (x - y).abs() <= tol * y.abs();
        assert!(close(a + b, c, 1e-9), "{link}: a + b = c: {a} + {b} vs {c}");
        assert!(close(c, original[2], 1e-6), "{link}: c kept: {c}");
        assert!(close(a / original[0], scale, 1e-5), "{link}: a {a}");
        assert!(close(b / original[1], scale, 1e-5), "{link}: b {b}");
        assert!(
            robot
                .notes
                .iter()
                .any(|n| n.contains(&format!("{link:?}: inertia balanced"))),
            "a note for {link}: {:?}",
            robot.notes
        );
    }
    // bullet3's TwoJointRobot, unchanged: its two arms miss by 0.8 %.
    let two = load_urdf_file(
        &data("others/bullet3/TwoJointRobot_w_fixedJoints.urdf"),
        &balanced,
    )
    .unwrap();
    assert_eq!(two.notes.len(), 2, "{:?}", two.notes);
    // A physical inertia is left exactly as it was.
    let p = Params::default();
    let plain = load_urdf_str(&generate_urdf(&p), "<g>", &LoadOptions::default()).unwrap();
    let repaired = load_urdf_str(&generate_urdf(&p), "<g>", &balanced).unwrap();
    assert!(repaired.notes.is_empty(), "{:?}", repaired.notes);
    for link in &plain.links {
        let moments = principal_moments(&plain, &link.name);
        assert_eq!(
            moments,
            principal_moments(&repaired, &link.name),
            "{}",
            link.name
        );
    }
}
