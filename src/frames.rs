//! The frame and sign conventions, in one place.
//!
//! SI units, right-handed, z up (ROS REP-103). The robot's x is its rolling
//! direction, the shaft lies along its y. Wheel 1 is on −y (the right), wheel
//! 2 on +y (the left); the carriage position d is positive towards wheel 2.
//!
//! Angles about the shaft:
//! - φ, the wheels' rotation, is positive when they roll the robot forward
//!   (+x), i.e. a right-handed rotation about +y; x = ∫ r φ̇ (thesis C2).
//! - γ, the pendulum's angle from straight down, is positive when the
//!   pendulum's COM is ahead of the shaft, i.e. about −y (thesis p2 of 4.1).
//! - α, the motor angle (frame relative to shaft, joint `motor` about −y), so
//!   γ = α − φ. The thesis writes γ = α + φ "since φ is negative": its φ is
//!   measured about −y, and its constraint C2 (ẋ = r φ̇) then has the wrong sign.
//!
//! θ, the heading, is the rotation of the robot's x about world z; β, the
//! shaft's tilt, is positive when wheel 1 is higher (eq. 3.1: tan β = (r1 − r2)/ls).

use rapier3d_f64::math::Vector;

/// Unit vectors of the plane perpendicular to the shaft axis `a`: `up` (the
/// component of world z perpendicular to `a`) and `forward` = a × up.
pub fn shaft_plane(a: Vector) -> (Vector, Vector) {
    let up = (Vector::Z - Vector::Z.dot(a) * a).normalize();
    (up, a.cross(up))
}

/// Heading θ of a robot whose shaft axis (wheel 1 → wheel 2) is `a`, in (−π, π].
pub fn heading(a: Vector) -> f64 {
    (-a.x).atan2(a.y)
}

/// Tilt β of the shaft axis `a` (positive when wheel 1 is higher).
pub fn tilt(a: Vector) -> f64 {
    (-a.z).clamp(-1.0, 1.0).asin()
}

/// Angle of `v` about the shaft axis `a`, measured from `up` towards `forward`
/// (a right-handed rotation about +a turns up towards forward).
pub fn angle_about_shaft(a: Vector, v: Vector) -> f64 {
    let (up, forward) = shaft_plane(a);
    v.dot(forward).atan2(v.dot(up))
}

/// γ of a pendulum whose COM is at `angle` about the shaft
/// ([`angle_about_shaft`]: from up, about +y). γ is measured from down about
/// −y (forward positive), the opposite sense, so γ = π − angle, in (−π, π].
pub fn pendulum_angle(angle: f64) -> f64 {
    wrap(std::f64::consts::PI - angle)
}

/// `angle` moved by whole turns into [−π, π] (an angle already there is
/// returned unchanged, to the bit).
pub fn wrap(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle;
    while a > PI {
        a -= TAU;
    }
    while a < -PI {
        a += TAU;
    }
    a
}

/// Adds `raw` (in (−π, π]) to an unwrapped angle whose last raw value was `last_raw`.
pub fn unwrap(unwrapped: f64, last_raw: f64, raw: f64) -> f64 {
    unwrapped + wrap(raw - last_raw)
}
