//! What the logs draw (the links: [`super::links`]): the reduced model as a translucent ghost (wheels of radius
//! r1, r2, shaft, pendulum rod and bob, a radius label), paths, the ground.

use crate::state::State;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SpherePrimitive, TextPrimitive, Timestamp, Vector3,
};
use nalgebra::{UnitQuaternion, Vector3 as V3};

/// The world frame every other frame hangs from.
pub const WORLD: &str = "world";

/// On a slope, the gravity-level frame above [`WORLD`] (the ground's frame):
/// a view fixed in it shows the ground inclined.
pub const LEVEL: &str = "level";

/// [`LEVEL`] → [`WORLD`] on slope s: the ground's frame turned by s about y,
/// so that the world's gravity g·(sin s, 0, −cos s) points straight down.
pub fn level(time: Timestamp, slope: f64) -> FrameTransform {
    let (s, c) = (slope / 2.0).sin_cos();
    transform(time, LEVEL, WORLD, &[0.0, 0.0, 0.0, 0.0, s, 0.0, c])
}

/// A footprint pose in the ground's frame, as a pose in [`LEVEL`] on slope s:
/// its position turned with the ground, its heading the ground heading's
/// direction seen from above, so it stays level with gravity.
pub fn on_level(footprint: &[f64; 7], slope: f64) -> [f64; 7] {
    let turn = UnitQuaternion::from_euler_angles(0.0, slope, 0.0);
    let p = turn * V3::new(footprint[0], footprint[1], footprint[2]);
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        footprint[6],
        footprint[3],
        footprint[4],
        footprint[5],
    ));
    let ahead = turn * (q * V3::x());
    let (s, c) = (ahead.y.atan2(ahead.x) / 2.0).sin_cos();
    [p.x, p.y, p.z, 0.0, 0.0, s, c]
}

/// The multibody's footprint: on the ground under its root, turned by its
/// heading only, so a view that follows it stays level (ROS's `base_footprint`).
pub const FOOTPRINT: &str = "multibody/footprint";

/// The footprint's pose (x, y, z, qx, qy, qz, qw): under the shaft centre at
/// heading θ when the run has a [`State`], else under the root link at its yaw.
pub fn footprint(state: Option<&State>, root: &[f64; 7]) -> [f64; 7] {
    let (x, y, yaw) = match state {
        Some(s) => (s.x, s.y, s.theta),
        None => {
            let [_, _, _, qx, qy, qz, qw] = *root;
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz));
            (root[0], root[1], q.euler_angles().2)
        }
    };
    let (s, c) = (yaw / 2.0).sin_cos();
    [x, y, 0.0, 0.0, 0.0, s, c]
}

/// A run's colour ([`crate::scenario::run_colour`]) at opacity `alpha`.
pub fn run_colour(run: &str, alpha: f64) -> Color {
    let [r, g, b] = crate::scenario::run_colour(run).map(|c| f64::from(c) / 255.0);
    Color { r, g, b, a: alpha }
}

/// Simulated time t as a timestamp from the fixed epoch.
pub fn stamp(epoch_ns: u64, t: f64) -> Timestamp {
    let ns = epoch_ns + (t * 1e9).round() as u64;
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

pub(super) fn vector(v: V3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

pub(super) fn pose(p: V3<f64>, q: UnitQuaternion<f64>) -> Pose {
    Pose {
        position: Some(vector(p)),
        orientation: Some(quaternion(q)),
    }
}

fn point(p: V3<f64>) -> Point3 {
    Point3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// A transform from `parent` to `child` at a pose (x, y, z, qx, qy, qz, qw).
pub fn transform(time: Timestamp, parent: &str, child: &str, p: &[f64; 7]) -> FrameTransform {
    FrameTransform {
        timestamp: Some(time),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: p[0],
            y: p[1],
            z: p[2],
        }),
        rotation: Some(Quaternion {
            x: p[3],
            y: p[4],
            z: p[5],
            w: p[6],
        }),
    }
}

/// The pose of `child` in `parent`'s frame, both given in the world.
pub fn relative(parent: &[f64; 7], child: &[f64; 7]) -> [f64; 7] {
    let q = |p: &[f64; 7]| {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(p[6], p[3], p[4], p[5]))
    };
    let (qp, qc) = (q(parent), q(child));
    let t = qp.inverse()
        * (V3::new(child[0], child[1], child[2]) - V3::new(parent[0], parent[1], parent[2]));
    let r = qp.inverse() * qc;
    [t.x, t.y, t.z, r.i, r.j, r.k, r.w]
}

/// The reduced model's frame at a sample: at the shaft centre, heading θ,
/// tilted by β (wheel 1, at −y, higher for β > 0).
pub fn ghost_pose(s: &State) -> [f64; 7] {
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, s.theta)
        * UnitQuaternion::from_euler_angles(-s.beta, 0.0, 0.0);
    [s.x, s.y, s.height, q.i, q.j, q.k, q.w]
}

/// The ghost of a reduced run at a sample, in its frame `frame`: two wheels of
/// radius r1 and r2 (translucent) with a spoke at φ, the shaft, the pendulum
/// rod and an opaque bob at γ, and a label with the radii.
pub fn ghost(run: &str, frame: &str, s: &State, ls: f64, lp: f64, time: Timestamp) -> SceneEntity {
    let (wheel, solid) = (run_colour(run, 0.35), run_colour(run, 1.0));
    let axle = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
    let mut e = SceneEntity {
        timestamp: Some(time),
        frame_id: frame.into(),
        id: format!("ghost/{run}"),
        frame_locked: true,
        ..SceneEntity::default()
    };
    let mut spokes = Vec::new();
    for (side, r) in [(-1.0, s.r1), (1.0, s.r2)] {
        let hub = V3::new(0.0, side * ls / 2.0, 0.0);
        e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(hub, axle)),
            size: Some(Vector3 {
                x: 2.0 * r,
                y: 2.0 * r,
                z: 0.012,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(wheel),
        });
        spokes.push(point(hub));
        spokes.push(point(hub + r * V3::new(-s.phi.sin(), 0.0, -s.phi.cos())));
    }
    spokes.push(point(V3::new(0.0, -ls / 2.0, 0.0)));
    spokes.push(point(V3::new(0.0, ls / 2.0, 0.0)));
    let bob = V3::new(0.0, s.d, 0.0) + lp * V3::new(s.gamma.sin(), 0.0, -s.gamma.cos());
    spokes.push(point(V3::new(0.0, s.d, 0.0)));
    spokes.push(point(bob));
    e.lines.push(LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineList as i32,
        pose: Some(pose(V3::zeros(), UnitQuaternion::identity())),
        thickness: 0.006,
        scale_invariant: false,
        points: spokes,
        color: Some(solid),
        ..LinePrimitive::default()
    });
    e.spheres.push(SpherePrimitive {
        pose: Some(pose(bob, UnitQuaternion::identity())),
        size: Some(Vector3 {
            x: 0.035,
            y: 0.035,
            z: 0.035,
        }),
        color: Some(solid),
    });
    e.texts.push(TextPrimitive {
        pose: Some(pose(V3::new(0.0, 0.0, 0.16), UnitQuaternion::identity())),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(solid),
        text: format!("{run}: r1 = {:.4} m, r2 = {:.4} m", s.r1, s.r2),
    });
    e
}

/// A run's whole path as a line strip in the world, just above the ground
/// (a multibody's above the reduced runs', and thicker, so it is never
/// hidden under theirs), with a dot and a label where the run ends.
pub fn path(run: &str, samples: &[State], time: Timestamp) -> SceneEntity {
    let stride = (samples.len() / 500).max(1);
    let reference = crate::scenario::RunId::names_multibody(run);
    let (z, thickness) = if reference {
        (0.003, 4.0)
    } else {
        (0.001, 3.0)
    };
    let points = samples
        .iter()
        .step_by(stride)
        .chain(samples.last())
        .map(|s| point(V3::new(s.x, s.y, z)))
        .collect();
    let colour = run_colour(run, 1.0);
    let mut e = SceneEntity {
        timestamp: Some(time),
        frame_id: WORLD.into(),
        id: format!("path/{run}"),
        lines: vec![LinePrimitive {
            r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
            pose: Some(pose(V3::zeros(), UnitQuaternion::identity())),
            thickness,
            scale_invariant: true,
            points,
            color: Some(colour),
            ..LinePrimitive::default()
        }],
        ..SceneEntity::default()
    };
    if let Some(end) = samples.last() {
        let at = |z: f64| Some(pose(V3::new(end.x, end.y, z), UnitQuaternion::identity()));
        e.spheres.push(SpherePrimitive {
            pose: at(0.002),
            size: Some(vector(V3::new(0.03, 0.03, 0.004))),
            color: Some(colour),
        });
        e.texts.push(TextPrimitive {
            pose: at(0.05),
            billboard: true,
            font_size: 12.0,
            scale_invariant: true,
            color: Some(colour),
            text: format!("{run} ends, t = {:.1} s", end.t),
        });
    }
    e
}

/// The ground: a thin dark slab centred under the paths, translucent so the
/// viewer's grid shows through.
pub fn ground(centre: (f64, f64), half: f64, time: Timestamp) -> SceneEntity {
    SceneEntity {
        timestamp: Some(time),
        frame_id: WORLD.into(),
        id: "ground".into(),
        cubes: vec![CubePrimitive {
            pose: Some(pose(
                V3::new(centre.0, centre.1, -0.001),
                UnitQuaternion::identity(),
            )),
            size: Some(Vector3 {
                x: 2.0 * half,
                y: 2.0 * half,
                z: 0.002,
            }),
            color: Some(Color {
                r: 0.35,
                g: 0.36,
                b: 0.38,
                a: 0.6,
            }),
        }],
        ..SceneEntity::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_frame_turns_the_grounds_gravity_straight_down() {
        let slope = 0.3;
        let t = level(Timestamp::new(0, 0), slope);
        let r = t.rotation.unwrap();
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
        // The multibody's gravity in the ground's frame (Settings::gravity).
        let g = V3::new(slope.sin(), 0.0, -slope.cos());
        let down = q * g;
        assert!((down - V3::new(0.0, 0.0, -1.0)).norm() < 1e-15, "{down}");
        // Ahead (+x) along the ground runs downhill in the level frame.
        assert!((q * V3::x()).z < 0.0);
        assert_eq!(
            (t.parent_frame_id.as_str(), t.child_frame_id.as_str()),
            (LEVEL, WORLD)
        );
        // A footprint 1 m down the slope, heading ahead: in the level frame
        // it is cos s ahead and sin s below, heading still ahead.
        let f = on_level(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], slope);
        let expected = [slope.cos(), 0.0, -slope.sin(), 0.0, 0.0, 0.0, 1.0];
        assert!(
            f.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-15),
            "{f:?}"
        );
    }
}
