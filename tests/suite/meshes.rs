//! `<collision><mesh>`: STL, OBJ and COLLADA files found (relative,
//! absolute, `package://`), made shapes, and dropped onto the ground to rest
//! where their geometry says; the Panda with its nine collision meshes; and
//! the errors for what cannot be found or read.

use monodrive::robot::{
    load_urdf_file, load_urdf_str, Base, LoadOptions, LoadedRobot, MeshCollision,
};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use std::path::{Path, PathBuf};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// A one-link URDF: 1 kg with inertia `i`·1, its collision the mesh at `file`.
fn one_mesh_urdf(file: &Path, scale: f64, i: f64) -> String {
    format!(
        r#"<robot name="mesh_body">
  <link name="body">
    <inertial><mass value="1"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="{}" scale="{scale} {scale} {scale}"/></geometry></collision>
  </link>
</robot>"#,
        file.display()
    )
}

/// Drops the robot's root from `pose` onto flat ground (1 ms steps, 4 s) and
/// returns the root body's resting pose and its colliders' lowest point.
fn drop_onto_ground(mut robot: LoadedRobot, pose: Pose) -> (Pose, f64) {
    robot.set_root_pose(pose);
    let ground = robot.world.insert_body(RigidBodyBuilder::fixed());
    robot.world.insert_collider(
        ColliderBuilder::cuboid(10.0, 10.0, 0.5).translation(Vector::new(0.0, 0.0, -0.5)),
        Some(ground),
    );
    robot.world.gravity = Vector::new(0.0, 0.0, -9.81);
    robot.world.integration_parameters.dt = 1e-3;
    for _ in 0..4000 {
        robot.world.step();
    }
    let body = &robot.world.bodies[robot.links[robot.root].body];
    assert!(
        body.linvel().length() < 1e-3,
        "still moving at {:?}",
        body.linvel()
    );
    let lowest = robot
        .world
        .colliders
        .iter()
        .filter(|(_, c)| c.parent() == Some(robot.links[robot.root].body))
        .map(|(_, c)| c.compute_aabb().mins.z)
        .fold(f64::INFINITY, f64::min);
    (*body.position(), lowest)
}

#[test]
fn a_tetrahedron_tipped_onto_its_vertex_falls_and_rests_on_a_face() {
    // Regular tetrahedron, edge a = 0.2 m (tetrahedron.stl, read through the
    // relative filename of tetrahedron.urdf). Posed on a vertex, tipped 0.3 rad,
    // it falls over; on any face its centroid is the inradius a/(2√6) = 40.82 mm
    // up, where on an edge it would be a/(2√2) = 70.7 mm and on a vertex 3× the inradius.
    let robot = load_urdf_file(&data("meshes/tetrahedron.urdf"), &LoadOptions::default()).unwrap();
    // Vertex (1,1,1)/√3 pointing down, then tipped about x.
    let down = Rotation::from_rotation_arc(Vector::new(1.0, 1.0, 1.0).normalize(), -Vector::Z);
    let start = Pose::from_parts(
        Vector::new(0.0, 0.0, 0.15),
        Rotation::from_rotation_x(0.3) * down,
    );
    let (rest, lowest) = drop_onto_ground(robot, start);
    let inradius = 0.2 / (2.0 * 6f64.sqrt());
    assert!(
        (rest.translation.z - inradius).abs() < 1.5e-3,
        "centroid at {:.5} m, inradius {inradius:.5} m",
        rest.translation.z
    );
    assert!(lowest.abs() < 1.5e-3, "lowest point at {lowest:.5} m");
}

#[test]
fn a_scaled_obj_cube_and_a_collada_box_rest_at_their_half_heights() {
    // cube.obj is the unit cube, scaled to 0.1 m; box.dae is 0.3 × 0.2 × 0.1 m,
    // dropped tilted about x so it settles on its largest face. Both as hulls
    // and as triangle meshes.
    let cases = [
        ("meshes/cube.obj", 0.1, 0.05, 0.0),
        ("meshes/box.dae", 1.0, 0.05, 0.2),
    ];
    for mode in [MeshCollision::ConvexHull, MeshCollision::TriMesh] {
        for (file, scale, half_height, tilt) in cases {
            let options = LoadOptions {
                mesh_collision: mode,
                ..LoadOptions::default()
            };
            let urdf = one_mesh_urdf(&data(file), scale, 1e-3);
            let robot = load_urdf_str(&urdf, file, &options).unwrap();
            let start =
                Pose::from_parts(Vector::new(0.0, 0.0, 0.2), Rotation::from_rotation_x(tilt));
            let (rest, lowest) = drop_onto_ground(robot, start);
            assert!(
                (rest.translation.z - half_height).abs() < 1.5e-3,
                "{file} ({mode:?}): centre at {:.5} m, expected {half_height}",
                rest.translation.z
            );
            assert!(
                lowest.abs() < 1.5e-3,
                "{file} ({mode:?}): lowest at {lowest:.5}"
            );
        }
    }
}

/// The axis-aligned bounds of a binary STL's vertices, read independently of
/// mesh-loader (80-byte header, triangle count, 50 bytes per triangle).
fn binary_stl_bounds(path: &Path) -> ([f32; 3], [f32; 3]) {
    let bytes = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(
        bytes.len(),
        84 + 50 * n,
        "{} is a binary STL",
        path.display()
    );
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for t in 0..n {
        for v in 0..3 {
            for a in 0..3 {
                let at = 84 + 50 * t + 12 + 12 * v + 4 * a;
                let x = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
                lo[a] = lo[a].min(x);
                hi[a] = hi[a].max(x);
            }
        }
    }
    (lo, hi)
}

#[test]
fn the_panda_loads_with_its_nine_collision_meshes() {
    let options = LoadOptions {
        base: Base::Fixed,
        package_path: vec![data("others")],
        ..LoadOptions::default()
    };
    let panda = load_urdf_file(&data("others/panda.urdf"), &options).unwrap();
    assert!(
        panda.ignored.iter().all(|i| !i.contains("mesh")),
        "{:?}",
        panda.ignored
    );
    let hulls: Vec<&Collider> = panda
        .world
        .colliders
        .iter()
        .map(|(_, c)| c)
        .filter(|c| c.shape().as_convex_polyhedron().is_some())
        .collect();
    assert_eq!(hulls.len(), 9, "7 links, the hand and link0");
    // link0's hull spans exactly its STL's vertices (its collision has no origin,
    // and the fixed root sits at the world origin).
    let link0 = panda.link("panda_link0").unwrap();
    let collider = panda
        .world
        .colliders
        .iter()
        .find(|(_, c)| c.parent() == Some(panda.links[link0].body))
        .unwrap()
        .1;
    let aabb = collider.compute_aabb();
    let stl = data("others/example-robot-data/robots/panda_description/meshes/collision/link0.stl");
    let (lo, hi) = binary_stl_bounds(&stl);
    for a in 0..3 {
        assert!(
            (aabb.mins[a] - lo[a] as f64).abs() < 1e-6,
            "axis {a}: {} vs {}",
            aabb.mins[a],
            lo[a]
        );
        assert!(
            (aabb.maxs[a] - hi[a] as f64).abs() < 1e-6,
            "axis {a}: {} vs {}",
            aabb.maxs[a],
            hi[a]
        );
    }
}

#[test]
fn a_package_directory_may_be_the_package_itself() {
    // package://example-robot-data/… in DIR = …/example-robot-data.
    let options = LoadOptions {
        base: Base::Fixed,
        package_path: vec![data("others/example-robot-data")],
        ..LoadOptions::default()
    };
    let pendulum = load_urdf_file(&data("others/double_pendulum.urdf"), &options).unwrap();
    assert_eq!(pendulum.world.colliders.len(), 3);
}

/// The error of loading `urdf` (named `file`) with `options`.
fn load_error(urdf: &str, file: &str, options: &LoadOptions) -> String {
    match load_urdf_str(urdf, file, options) {
        Ok(_) => panic!("{file} loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn meshes_that_cannot_be_found_or_read_are_errors_that_name_them() {
    let defaults = LoadOptions::default();
    let panda = std::fs::read_to_string(data("others/panda.urdf")).unwrap();
    let e = load_error(&panda, "panda.urdf", &defaults);
    for part in [
        "panda.urdf:7",
        "panda_link0",
        "package \"example-robot-data\" not found",
        "--package-path",
    ] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
    let elsewhere = LoadOptions {
        package_path: vec![data("meshes")],
        ..LoadOptions::default()
    };
    let e = load_error(&panda, "panda.urdf", &elsewhere);
    assert!(e.contains("searched") && e.contains("meshes"), "{e}");

    let cases = [
        ("meshes/missing.stl", "no file at"),
        (
            "meshes/not_a_mesh.stl",
            "a binary STL of 19 bytes: expected at least its 84-byte header",
        ),
        ("meshes/flat.obj", "convex hull has no volume"),
        ("meshes/bad_accessor.dae", "the reader failed"),
        (
            "meshes/lying_count.stl",
            "header claims 4000000000 triangles (200000000084 bytes), but it is 284 bytes",
        ),
    ];
    for (file, says) in cases {
        let e = load_error(
            &one_mesh_urdf(&data(file), 1.0, 1e-3),
            "body.urdf",
            &defaults,
        );
        assert!(e.contains(says) && e.contains("\"body\""), "{file}: {e}");
        assert!(
            e.contains(&data(file).display().to_string()),
            "{file}: names the path: {e}"
        );
    }
    // Special files are refused before they are read: a device, a /proc file.
    let links = std::env::temp_dir().join(format!("monodrive-special-{}", std::process::id()));
    std::fs::create_dir_all(&links).unwrap();
    for (target, says) in [
        (
            "/dev/zero",
            "is a character device: expected a regular file",
        ),
        ("/proc/self/status", "whose size is 0"),
    ] {
        let link = links.join("special.stl");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(target, &link).unwrap();
        let e = load_error(&one_mesh_urdf(&link, 1.0, 1e-3), "body.urdf", &defaults);
        assert!(e.contains(says), "{target}: {e}");
    }
    std::fs::remove_dir_all(&links).unwrap();
    let relative = one_mesh_urdf(Path::new("cube.obj"), 1.0, 1e-3);
    let e = load_error(&relative, "<text>", &defaults);
    assert!(e.contains("relative"), "{e}");
}

#[test]
fn bullet3s_panda_finds_its_package_beside_the_urdf_with_no_flags() {
    // package://meshes/collision/link0.obj, with franka_panda/meshes/ beside
    // the URDF and no package directory set: PyBullet's convention.
    let file = data("others/bullet3/franka_panda/panda.urdf");
    let panda = load_urdf_file(&file, &LoadOptions::default()).unwrap();
    assert_eq!(panda.notes.len(), 1, "{:?}", panda.notes);
    assert!(
        panda.notes[0].contains("package \"meshes\" found beside the URDF"),
        "{:?}",
        panda.notes
    );
    let urdf = std::fs::read_to_string(&file).unwrap();
    let urdf_mass: f64 = urdf
        .split("<mass value=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse::<f64>().unwrap())
        .sum();
    let mass: f64 = panda.links.iter().map(|l| l.mass).sum();
    assert!((mass - urdf_mass).abs() < 1e-9, "{mass} vs {urdf_mass}");
    // link0's hull spans exactly its OBJ's vertices (the root floats at the
    // world origin before it is placed).
    let link0 = panda.links[panda.link("panda_link0").unwrap()].body;
    let collider = panda
        .world
        .colliders
        .iter()
        .find(|(_, c)| c.parent() == Some(link0))
        .unwrap()
        .1;
    let aabb = collider.compute_aabb();
    let obj = std::fs::read_to_string(data(
        "others/bullet3/franka_panda/meshes/collision/link0.obj",
    ))
    .unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for line in obj.lines().filter(|l| l.starts_with("v ")) {
        let v: Vec<f64> = line[2..]
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        for a in 0..3 {
            (lo[a], hi[a]) = (lo[a].min(v[a]), hi[a].max(v[a]));
        }
    }
    for a in 0..3 {
        assert!((aabb.mins[a] - lo[a]).abs() < 1e-6, "axis {a}");
        assert!((aabb.maxs[a] - hi[a]).abs() < 1e-6, "axis {a}");
    }
    // A package neither in a package directory nor beside the URDF stays an error.
    let e = load_error(
        &urdf.replace("package://meshes/", "package://absent/"),
        "panda.urdf",
        &LoadOptions {
            urdf_dir: file.parent().map(Path::to_path_buf),
            ..LoadOptions::default()
        },
    );
    assert!(
        e.contains("package \"absent\" not found") && e.contains("nor beside the URDF"),
        "{e}"
    );
}
