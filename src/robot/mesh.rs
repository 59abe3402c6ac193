//! `<mesh>` collisions: the filename resolved (`package://`, `file://`,
//! absolute, or relative to the URDF's directory), the file read by
//! mesh-loader (STL, OBJ, COLLADA), scaled by `<mesh scale>`, and made a parry
//! shape — its convex hull, as MuJoCo, PyBullet and Drake's point contact
//! treat a moving body's mesh, or the triangle mesh itself.

use super::LoadOptions;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::SharedShape;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// The largest mesh file read \[bytes\] (for collisions, and embedded in a
/// log); 16 times that with `--allow-large`.
pub const MAX_MESH_BYTES: u64 = 64 << 20;

/// How a `<collision><mesh>` is simulated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum MeshCollision {
    /// Its convex hull: robust contact, the other engines' default.
    #[default]
    ConvexHull,
    /// Its triangles as they are (concave, hollow inside; fine against the
    /// ground, not between two moving meshes).
    TriMesh,
}

/// The directories that `package://NAME/…` is looked up in after any given on
/// the command line: each of `ROS_PACKAGE_PATH`'s (ROS 1), then each
/// `AMENT_PREFIX_PATH` prefix's `share/` (ROS 2, and pip's `cmeel.prefix`).
pub fn package_path_from_env() -> Vec<PathBuf> {
    let split = |var: &str| -> Vec<PathBuf> {
        std::env::var_os(var)
            .map(|v| std::env::split_paths(&v).collect())
            .unwrap_or_default()
    };
    let mut dirs = split("ROS_PACKAGE_PATH");
    dirs.extend(
        split("AMENT_PREFIX_PATH")
            .into_iter()
            .map(|p| p.join("share")),
    );
    dirs.retain(|d| !d.as_os_str().is_empty());
    dirs
}

/// The file a URDF mesh filename names when loaded with `options`
/// ([`MeshSource`]'s rules), for what draws it.
pub fn resolve_mesh(filename: &str, options: &LoadOptions) -> Result<PathBuf, String> {
    MeshSource::new(options).resolve(filename)
}

/// Where a URDF's meshes are found (the load options' URDF directory and
/// package path) and how they are made shapes (their mesh collision).
pub(super) struct MeshSource<'a> {
    options: &'a LoadOptions,
    /// Shapes already made, by resolved file and scale.
    made: HashMap<(PathBuf, [u64; 3]), SharedShape>,
    /// Packages found beside the URDF, not in a package directory
    /// ([`MeshSource::find_in_packages`]), with that directory.
    beside: std::cell::RefCell<BTreeMap<String, PathBuf>>,
}

impl<'a> MeshSource<'a> {
    /// A source with nothing made yet.
    pub fn new(options: &'a LoadOptions) -> Self {
        Self {
            options,
            made: HashMap::new(),
            beside: Default::default(),
        }
    }

    /// A note for each package found beside the URDF.
    pub fn notes(&self) -> Vec<String> {
        let beside = self.beside.borrow();
        let note = |(package, dir): (&String, &PathBuf)| {
            format!(
                "package {package:?} found beside the URDF, in {} (no package directory names it; PyBullet's and MuJoCo's convention)",
                dir.display()
            )
        };
        beside.iter().map(note).collect()
    }

    /// The shape of `<mesh filename scale>`, in the mesh's own frame; the
    /// error says what was wrong with the file or where it was looked for.
    pub fn shape(&mut self, filename: &str, scale: [f64; 3]) -> Result<SharedShape, String> {
        let path = self.resolve(filename)?;
        let key = (path.clone(), scale.map(f64::to_bits));
        if let Some(shape) = self.made.get(&key) {
            return Ok(shape.clone());
        }
        let max = MAX_MESH_BYTES * if self.options.allow_large { 16 } else { 1 };
        let mode = self.options.mesh_collision;
        let shape = read_shape(&path, scale, mode, max).map_err(|e| {
            if path == Path::new(filename) {
                format!("mesh {filename:?}: {e}")
            } else {
                format!("mesh {filename:?} ({}): {e}", path.display())
            }
        })?;
        self.made.insert(key, shape.clone());
        Ok(shape)
    }

    /// The file a mesh filename names: `package://NAME/REST` is `DIR/NAME/REST`
    /// (or `DIR/REST` when DIR is itself named NAME) for the first package
    /// directory holding NAME; `file://` and plain paths are absolute or
    /// relative to the URDF's directory.
    fn resolve(&self, filename: &str) -> Result<PathBuf, String> {
        let path = if let Some(rest) = filename.strip_prefix("package://") {
            self.find_in_packages(filename, rest)?
        } else {
            let plain = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
            match self.options.urdf_dir.as_deref() {
                _ if plain.is_absolute() => plain.to_path_buf(),
                Some(dir) => dir.join(plain),
                None => {
                    return Err(format!(
                        "mesh {filename:?} is relative, and URDF text has no directory to resolve it from; expected the URDF loaded from its file"
                    ))
                }
            }
        };
        if path.exists() {
            Ok(path)
        } else {
            Err(format!(
                "mesh {filename:?}: no file at {}; expected the mesh file there",
                path.display()
            ))
        }
    }

    /// `package://NAME/REST` looked up in the package directories.
    fn find_in_packages(&self, filename: &str, rest: &str) -> Result<PathBuf, String> {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        if package.is_empty() || inner.is_empty() {
            return Err(format!("mesh {filename:?}: expected package://NAME/PATH"));
        }
        let packages = &self.options.package_path;
        for dir in packages {
            if dir.file_name().is_some_and(|n| n == package) {
                return Ok(dir.join(inner));
            }
            if dir.join(package).is_dir() {
                return Ok(dir.join(package).join(inner));
            }
        }
        // PyBullet and MuJoCo's importer resolve package://NAME/… against the
        // URDF's own folder (bullet3's panda.urdf: package://meshes/…).
        if let Some(dir) = self.options.urdf_dir.as_deref() {
            if dir.join(package).is_dir() {
                let beside = dir.join(package);
                self.beside
                    .borrow_mut()
                    .insert(package.into(), beside.clone());
                return Ok(beside.join(inner));
            }
        }
        let searched = if packages.is_empty() {
            "no package directories are set".to_string()
        } else {
            let dirs: Vec<String> = packages.iter().map(|d| d.display().to_string()).collect();
            format!("searched {}", dirs.join(", "))
        };
        Err(format!(
            "mesh {filename:?}: package {package:?} not found ({searched}, nor beside the URDF); expected --package-path DIR, with DIR/{package}/ in it, or ROS_PACKAGE_PATH / AMENT_PREFIX_PATH naming it"
        ))
    }
}

/// Reads a mesh file (at most `max_bytes`) and makes its shape, each vertex
/// scaled component-wise by `scale`.
fn read_shape(
    path: &Path,
    scale: [f64; 3],
    mode: MeshCollision,
    max_bytes: u64,
) -> Result<SharedShape, String> {
    let mesh = read_mesh(path, max_bytes)?;
    let vertices: Vec<Vector> = mesh
        .vertices
        .iter()
        .map(|&[x, y, z]| Vector::new(x as f64, y as f64, z as f64) * Vector::from_array(scale))
        .collect();
    if mesh.faces.is_empty() {
        return Err("has no triangles; expected a closed surface".into());
    }
    if vertices.iter().any(|v| !v.is_finite()) {
        return Err("has a non-finite vertex; expected finite coordinates".into());
    }
    let named = |&i: &u32| (i as usize) < vertices.len();
    if !mesh.faces.iter().flatten().all(named) {
        return Err("has a face that names a missing vertex".into());
    }
    match mode {
        MeshCollision::ConvexHull => SharedShape::convex_hull(&vertices)
            .filter(has_volume)
            .ok_or_else(|| {
                "its convex hull has no volume (a flat or degenerate mesh); expected a solid, or --mesh-collision trimesh".into()
            }),
        MeshCollision::TriMesh => SharedShape::trimesh(vertices, mesh.faces)
            .map_err(|e| format!("not a valid triangle mesh: {e}")),
    }
}

/// A mesh file's triangles, all its meshes merged into one.
fn read_mesh(path: &Path, max_bytes: u64) -> Result<mesh_loader::Mesh, String> {
    let capped = |p: &Path| crate::input::read_capped(p, max_bytes);
    let bytes = capped(path).map_err(|e| format!("{e} (--allow-large lifts the cap 16-fold)"))?;
    check_stl_count(path, &bytes)?;
    // mesh-loader asserts on some malformed COLLADA (an accessor longer than
    // its array): its panic is this file's error, not the harness's.
    quiet_mesh_loader_panics();
    // An OBJ's materials are read through the same cap.
    let read = std::panic::catch_unwind(|| {
        mesh_loader::Loader::default()
            .merge_meshes(true)
            .load_from_slice_with_reader(&bytes, path, capped)
    });
    let unreadable = |why: String| format!("not a readable STL, OBJ or COLLADA mesh: {why}");
    match read {
        Ok(scene) => Ok(scene
            .map_err(|e| unreadable(e.to_string()))?
            .meshes
            .into_iter()
            .next()
            .unwrap_or_default()),
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(unreadable(format!("the reader failed ({why})")))
        }
    }
}

/// Refuses a binary STL whose triangle count disagrees with its size
/// (80-byte header, u32 count, 50 bytes a triangle); an ASCII STL starts with `solid`.
fn check_stl_count(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let is_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    if !is_stl || bytes.starts_with(b"solid") {
        return Ok(());
    }
    let Some(count) = bytes.get(80..84) else {
        return Err(format!(
            "a binary STL of {} bytes: expected at least its 84-byte header",
            bytes.len()
        ));
    };
    let count = u32::from_le_bytes(count.try_into().expect("4 bytes")) as u64;
    let expected = 84 + 50 * count;
    if expected != bytes.len() as u64 {
        return Err(format!(
            "a binary STL whose header claims {count} triangles ({expected} bytes), but it is {} bytes",
            bytes.len()
        ));
    }
    Ok(())
}

/// Whether a hull encloses a volume: more than 1e-9 of its bounding box's
/// (parry builds a hull of coplanar points, flat and without volume).
fn has_volume(hull: &SharedShape) -> bool {
    let extents = hull.compute_local_aabb().extents();
    let volume = hull.mass_properties(1.0).mass();
    volume > 1e-9 * extents.x * extents.y * extents.z
}

/// Installs, once, a panic hook that keeps mesh-loader's own panics quiet
/// (they become the mesh's error, so the default hook's "thread panicked"
/// message would be noise) and hands every other panic to the hook before it.
fn quiet_mesh_loader_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let in_mesh_loader = info
                .location()
                .is_some_and(|l| l.file().contains("mesh-loader"));
            if !in_mesh_loader {
                previous(info);
            }
        }));
    });
}
