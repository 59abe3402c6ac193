//! The multibody's links as the logs draw them: each link's URDF visuals
//! (boxes, cylinders, spheres, capsules, and meshes embedded as models),
//! locked to its frame. A link whose visual mesh cannot be found is drawn
//! from its collision geometry instead, and the log says so.

use super::scene::{pose, vector};
use crate::error::Error;
use crate::robot::{resolve_mesh, LoadOptions, MAX_MESH_BYTES};
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, ModelPrimitive, SceneEntity, SpherePrimitive,
    Timestamp, Vector3,
};
use nalgebra::{UnitQuaternion, Vector3 as V3};

/// Grey, for links without a colour and for collision geometry.
const GREY: Color = Color {
    r: 0.6,
    g: 0.6,
    b: 0.6,
    a: 1.0,
};

/// One entity per link of `urdf` (its meshes found as `options` finds
/// them), and a note for each link drawn from its collisions instead.
pub fn link_entities(
    urdf: &str,
    options: &LoadOptions,
    time: Timestamp,
) -> Result<(Vec<SceneEntity>, Vec<String>), Error> {
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| Error::Urdf {
        file: "<logged>".into(),
        line: None,
        element: "robot".into(),
        message: e.to_string(),
    })?;
    let (mut entities, mut notes) = (Vec::new(), Vec::new());
    for link in &robot.links {
        let mut e = SceneEntity {
            timestamp: Some(time),
            frame_id: link.name.clone(),
            id: format!("link/{}", link.name),
            frame_locked: true,
            ..SceneEntity::default()
        };
        let mut visuals = link
            .visual
            .iter()
            .map(|v| (&v.origin, &v.geometry, colour(&robot, &v.material)));
        let drawn = visuals.try_for_each(|(o, g, c)| draw(&mut e, o, g, Paint::Visual(c), options));
        if let Err(why) = drawn {
            e = SceneEntity {
                cubes: Vec::new(),
                cylinders: Vec::new(),
                spheres: Vec::new(),
                models: Vec::new(),
                ..e
            };
            let mut collisions = link.collision.iter().map(|c| (&c.origin, &c.geometry));
            let drawn =
                collisions.try_for_each(|(o, g)| draw(&mut e, o, g, Paint::Collision, options));
            notes.push(match drawn {
                Ok(()) => format!(
                    "link {:?} is drawn from its collision geometry: {why}",
                    link.name
                ),
                Err(also) => format!("link {:?} is not drawn: {why}; {also}", link.name),
            });
        }
        entities.push(e);
    }
    Ok((entities, notes))
}

/// A visual's colour: its own `<color>`, else its named material's, else grey.
fn colour(robot: &urdf_rs::Robot, material: &Option<urdf_rs::Material>) -> Color {
    let named = material.as_ref().and_then(|m| {
        m.color.clone().or_else(|| {
            let known = robot.materials.iter().find(|x| x.name == m.name);
            known.and_then(|x| x.color.clone())
        })
    });
    named.map_or(GREY, |c| Color {
        r: c.rgba.0[0],
        g: c.rgba.0[1],
        b: c.rgba.0[2],
        a: c.rgba.0[3],
    })
}

/// How a geometry is coloured.
#[derive(Clone, Copy)]
enum Paint {
    /// A visual's colour; a mesh keeps its own materials.
    Visual(Color),
    /// Collision geometry: all grey, meshes included.
    Collision,
}

/// Adds `geometry` at `origin` to `e`; a mesh is embedded whole (Z up, as
/// URDF meshes are: the layout sets the viewer's `meshUpAxis` to match).
fn draw(
    e: &mut SceneEntity,
    origin: &urdf_rs::Pose,
    geometry: &urdf_rs::Geometry,
    paint: Paint,
    options: &LoadOptions,
) -> Result<(), String> {
    let (colour, override_color) = match paint {
        Paint::Visual(c) => (c, false),
        Paint::Collision => (GREY, true),
    };
    let [x, y, z] = origin.xyz.0;
    let [roll, pitch, yaw] = origin.rpy.0;
    let rotation = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
    let at = |offset: V3<f64>| Some(pose(V3::new(x, y, z) + rotation * offset, rotation));
    let color = Some(colour);
    let sphere = |radius: f64, at| SpherePrimitive {
        pose: at,
        size: Some(vector(V3::repeat(2.0 * radius))),
        color,
    };
    let cylinder = |radius: f64, length: f64| CylinderPrimitive {
        pose: at(V3::zeros()),
        size: Some(vector(V3::new(2.0 * radius, 2.0 * radius, length))),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    };
    match geometry {
        urdf_rs::Geometry::Box { size } => e.cubes.push(CubePrimitive {
            pose: at(V3::zeros()),
            size: Some(vector(V3::from(size.0))),
            color,
        }),
        urdf_rs::Geometry::Cylinder { radius, length } => {
            e.cylinders.push(cylinder(*radius, *length))
        }
        urdf_rs::Geometry::Sphere { radius } => e.spheres.push(sphere(*radius, at(V3::zeros()))),
        urdf_rs::Geometry::Capsule { radius, length } => {
            e.cylinders.push(cylinder(*radius, *length));
            for end in [-0.5, 0.5] {
                e.spheres
                    .push(sphere(*radius, at(V3::new(0.0, 0.0, end * length))));
            }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let path = resolve_mesh(filename, options)?;
            let media_type = media_type(&path)
                .ok_or_else(|| format!("mesh {filename:?}: not STL, OBJ, COLLADA or glTF"))?;
            let max = MAX_MESH_BYTES * if options.allow_large { 16 } else { 1 };
            let data = crate::input::read_capped(&path, max).map_err(|e| {
                format!("mesh {filename:?} (a log embeds at most {max} bytes): {e}")
            })?;
            let [sx, sy, sz] = scale.as_ref().map_or([1.0; 3], |s| s.0);
            e.models.push(ModelPrimitive {
                pose: at(V3::zeros()),
                scale: Some(Vector3 {
                    x: sx,
                    y: sy,
                    z: sz,
                }),
                color,
                override_color,
                url: String::new(),
                media_type: media_type.into(),
                data: data.into(),
            });
        }
    }
    Ok(())
}

/// The media type Foxglove reads a mesh file as, from its extension.
fn media_type(path: &std::path::Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    Some(match ext.as_str() {
        "stl" => "model/stl",
        "obj" => "model/obj",
        "dae" => "model/vnd.collada+xml",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        _ => return None,
    })
}
