//! `monodrive urdf` (print the generated URDF) and `urdf check FILE`.

use super::{params, print_json};
use crate::cli::{BaseArgs, LoadArgs, MeshArgs, MeshMode, RobotArgs, UrdfCommand};
use monodrive::robot::{
    generate_urdf, load_urdf_file, package_path_from_env, Base, CheckReport, LoadOptions,
    MeshCollision,
};
use monodrive::Error;

/// Prints the URDF of `robot`'s parameters, or what loading `check`'s file gave.
pub(crate) fn run(check: Option<UrdfCommand>, robot: &RobotArgs) -> Result<(), Error> {
    match check {
        None => print!("{}", generate_urdf(&params(robot)?)),
        Some(UrdfCommand::Check { file, json, load }) => {
            let robot = load_urdf_file(&file, &load_options(&load))?;
            let report = CheckReport::new(&robot);
            if json {
                print_json(&report);
            } else {
                print!("{report}");
            }
        }
    }
    Ok(())
}

/// The loader's options from the command line's.
fn load_options(a: &LoadArgs) -> LoadOptions {
    LoadOptions {
        allow_large: a.allow_large,
        ..body_options(&a.base, &a.meshes)
    }
}

/// The loader's options from `--fixed-base`/`--floating-base`,
/// `--balance-inertia` and the mesh flags.
pub(crate) fn body_options(b: &BaseArgs, meshes: &MeshArgs) -> LoadOptions {
    LoadOptions {
        base: base(b),
        balance_inertia: b.balance_inertia,
        ..mesh_options(meshes)
    }
}

/// `--fixed-base` / `--floating-base`.
fn base(a: &BaseArgs) -> Base {
    match (a.fixed_base, a.floating_base) {
        (true, _) => Base::Fixed,
        (_, true) => Base::Floating,
        _ => Base::Conventional,
    }
}

/// The loader's mesh options from the command line's, with the environment's
/// package directories after `--package-path`'s.
pub(crate) fn mesh_options(a: &MeshArgs) -> LoadOptions {
    let mut package_path = a.package_path.clone();
    package_path.extend(package_path_from_env());
    LoadOptions {
        package_path,
        mesh_collision: match a.mesh_collision {
            MeshMode::Hull => MeshCollision::ConvexHull,
            MeshMode::Trimesh => MeshCollision::TriMesh,
        },
        ..LoadOptions::default()
    }
}
