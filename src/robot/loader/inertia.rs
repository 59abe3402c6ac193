//! `<inertial>` and `<origin>` as Rapier wants them: URDF poses, rpy
//! rotations, inertia tensors and their principal axes.

use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;

/// A URDF `<inertia>` as the rows of its symmetric tensor.
pub(super) fn inertia_rows(t: &urdf_rs::Inertia) -> [[f64; 3]; 3] {
    [
        [t.ixx, t.ixy, t.ixz],
        [t.ixy, t.iyy, t.iyz],
        [t.ixz, t.iyz, t.izz],
    ]
}

/// Mass, COM and inertia tensor (about the COM, in the link frame):
/// I_link = R · I_inertial · Rᵀ with R from `<inertial><origin rpy>`.
pub(super) fn link_inertial(link: &urdf_rs::Link) -> (f64, Vector, [[f64; 3]; 3]) {
    let i = &link.inertial;
    let local = inertia_rows(&i.inertia);
    let r = rpy_matrix(i.origin.rpy.0);
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let mut s = 0.0;
            for c in 0..3 {
                for d in 0..3 {
                    s += r[a][c] * local[c][d] * r[b][d];
                }
            }
            out[a][b] = s;
        }
    }
    (i.mass.value, Vector::from_array(i.origin.xyz.0), out)
}

/// URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) · Ry(pitch) · Rx(roll).
fn rpy_rotation([roll, pitch, yaw]: [f64; 3]) -> Rotation {
    Rotation::from_rotation_z(yaw)
        * Rotation::from_rotation_y(pitch)
        * Rotation::from_rotation_x(roll)
}

fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let m = rapier3d_f64::math::Matrix::from_quat(rpy_rotation(rpy));
    let c = m.to_cols_array_2d();
    // to_cols_array_2d gives columns; transpose to rows.
    [
        [c[0][0], c[1][0], c[2][0]],
        [c[0][1], c[1][1], c[2][1]],
        [c[0][2], c[1][2], c[2][2]],
    ]
}

/// Mass properties from a COM, a mass and an inertia tensor about the COM (link
/// frame), diagonalised by nalgebra. Parry's `MassProperties::with_inertia_matrix`
/// (glamx's eigensolver) pairs the moments with the wrong axes when two are equal:
/// the Franka Panda fingers' diag(a, a, b) came out as diag(b, a, a).
pub(super) fn principal_mass_properties(
    com: Vector,
    mass: f64,
    rows: [[f64; 3]; 3],
) -> MassProperties {
    let diagonal = rows[0][1] == 0.0 && rows[0][2] == 0.0 && rows[1][2] == 0.0;
    if diagonal {
        // Already principal: nothing to diagonalise, nothing to round.
        let moments = Vector::new(rows[0][0], rows[1][1], rows[2][2]).max(Vector::ZERO);
        return MassProperties::with_principal_inertia_frame(
            com,
            mass,
            moments,
            Rotation::IDENTITY,
        );
    }
    let eigen = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]).symmetric_eigen();
    let (mut axes, mut moments) = (eigen.eigenvectors, eigen.eigenvalues);
    if axes.determinant() < 0.0 {
        axes.swap_columns(1, 2);
        moments.swap_rows(1, 2);
    }
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(axes),
    );
    MassProperties::with_principal_inertia_frame(
        com,
        mass,
        Vector::new(
            moments[0].max(0.0),
            moments[1].max(0.0),
            moments[2].max(0.0),
        ),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A URDF `<origin>` as a pose.
pub(super) fn urdf_pose(origin: &urdf_rs::Pose) -> Pose {
    Pose::from_parts(Vector::from_array(origin.xyz.0), rpy_rotation(origin.rpy.0))
}

/// `--balance-inertia` (MuJoCo's `balanceinertia`, the repair chosen
/// differently): each link whose principal moments a ≤ b ≤ c break the
/// triangle inequality a + b ≥ c gets its two smaller moments scaled up by
/// c / (a + b), about the same principal axes, so that a + b = c. MuJoCo sets
/// all three to their mean, which for bullet3's xarm6 link2 multiplies the
/// smallest moment by 6; this is the smallest proportional change that makes
/// the body rigid (0.7 % there). Returns one note per link changed.
pub(super) fn balance_inertias(robot: &mut urdf_rs::Robot) -> Vec<String> {
    let mut notes = Vec::new();
    for link in &mut robot.links {
        let t = &mut link.inertial.inertia;
        let tensor = nalgebra::Matrix3::from_fn(|r, c| inertia_rows(t)[r][c]);
        let eigen = tensor.symmetric_eigen();
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
        let [a, b, c] = order.map(|i| eigen.eigenvalues[i]);
        let physical = [a, b, c].iter().all(|x| x.is_finite()) && a > 0.0;
        if link.inertial.mass.value <= 0.0 || !physical || a + b >= c {
            continue;
        }
        let scale = c / (a + b);
        let mut moments = eigen.eigenvalues;
        moments[order[0]] *= scale;
        moments[order[1]] *= scale;
        let v = eigen.eigenvectors;
        let m = v * nalgebra::Matrix3::from_diagonal(&moments) * v.transpose();
        (t.ixx, t.iyy, t.izz) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        (t.ixy, t.ixz, t.iyz) = (m[(0, 1)], m[(0, 2)], m[(1, 2)]);
        notes.push(format!(
            "link {:?}: inertia balanced (--balance-inertia): principal moments {a:.6e}, {b:.6e}, {c:.6e} → {:.6e}, {:.6e}, {c:.6e} (the two smaller × {scale:.6})",
            link.name,
            a * scale,
            b * scale
        ));
    }
    notes
}
