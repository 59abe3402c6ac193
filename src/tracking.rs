//! Closed-loop tracking of a planned path, the thesis' future work: the
//! carriage set point from the robot's error to the path, on any model.
//!
//! The path is the commands' geometry from the start pose: a turn by A is an
//! arc of the planning radius R, a straight by L a segment. At each control
//! tick the pose is projected on the path (arc length s, signed lateral offset
//! e_y, left positive; heading error e_θ = θ − θ_path(s)). On the unicycle
//! e_y' = sin e_θ, e_θ' = κ − κ_path (per metre of path), the curvature
//!
//! κ = κ_path − 2λ·sin e_θ − λ²·e_y
//!
//! makes e_y'' + 2λ·e_y' + λ²·e_y = 0: critically damped, decaying over 1/λ
//! of path. κ becomes a carriage set point by inverting the steering's
//! κ(d) = θ̇/v ([`Steering::carriage_for_curvature`]), saturated at the
//! travel. The run ends when the projection passes the path's end.

use crate::frames::wrap;
use crate::motion::{Command, Pose};
use crate::reduced::steering::Steering;

/// One piece of the path: from `start`, `length` of path at curvature `curvature`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    start: Pose,
    /// \[m\].
    length: f64,
    /// 1/R, positive turning left; 0 for a straight \[1/m\].
    curvature: f64,
}

impl Piece {
    /// The pose `u` metres along the piece.
    fn at(&self, u: f64) -> Pose {
        let (p, k) = (self.start, self.curvature);
        let theta = p.theta + k * u;
        let (x, y) = if k == 0.0 {
            (p.x + u * p.theta.cos(), p.y + u * p.theta.sin())
        } else {
            (
                p.x + (theta.sin() - p.theta.sin()) / k,
                p.y - (theta.cos() - p.theta.cos()) / k,
            )
        };
        Pose { x, y, theta }
    }

    /// The arc length of the point of the piece (extended beyond its ends)
    /// nearest to (x, y).
    fn project(&self, x: f64, y: f64) -> f64 {
        let (p, k) = (self.start, self.curvature);
        if k == 0.0 {
            return (x - p.x) * p.theta.cos() + (y - p.y) * p.theta.sin();
        }
        // Around the arc's centre, measured from the piece's midpoint, so
        // that a turn of up to 2π projects without ambiguity.
        let (cx, cy) = (p.x - p.theta.sin() / k, p.y + p.theta.cos() / k);
        let mid = self.at(self.length / 2.0);
        let polar = |x: f64, y: f64| (y - cy).atan2(x - cx);
        self.length / 2.0 + wrap(polar(x, y) - polar(mid.x, mid.y)) / k
    }
}

/// The path of a command list driven from `start` on radius `radius`.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    pieces: Vec<Piece>,
}

impl Path {
    /// Each turn an arc of `radius`, each straight a segment, end to end.
    pub fn of_commands(start: Pose, commands: &[Command], radius: f64) -> Self {
        let mut pieces: Vec<Piece> = Vec::new();
        let mut pose = start;
        for c in commands {
            let piece = match *c {
                Command::Turn { angle } => Piece {
                    start: pose,
                    length: angle.abs() * radius,
                    curvature: angle.signum() / radius,
                },
                Command::Straight { length } => Piece {
                    start: pose,
                    length,
                    curvature: 0.0,
                },
            };
            pose = piece.at(piece.length);
            pieces.push(piece);
        }
        Self { pieces }
    }

    /// Where the path ends.
    pub fn end(&self) -> Option<Pose> {
        self.pieces.last().map(|p| p.at(p.length))
    }
}

/// The tracker's gain and the steering it inverts.
#[derive(Debug, Clone)]
pub struct Tracker {
    path: Path,
    steering: Steering,
    /// Carriage travel \[m\].
    d_max: f64,
    /// λ: 1/λ is the length of path over which an error decays \[1/m\].
    lambda: f64,
    /// The piece the robot is on.
    piece: usize,
}

/// The decay rate of the default tracker: errors die out over 0.2 m of path,
/// a third of the robot's minimum turning radius (measured on the multibody:
/// 0.1 m saturates the carriage on every foot step, 0.5 m leaves the ch. 5
/// goals centimetres off after the turns' ramps).
pub const DEFAULT_LAMBDA: f64 = 5.0;

impl Tracker {
    /// Tracks `path` by inverting `steering`, the carriage saturated at ±`d_max`.
    pub fn new(path: Path, steering: Steering, d_max: f64, lambda: f64) -> Self {
        Self {
            path,
            steering,
            d_max,
            lambda,
            piece: 0,
        }
    }

    /// The carriage set point at `pose`, or `None` once the robot has passed
    /// the path's end.
    pub fn set_point(&mut self, pose: Pose) -> Option<f64> {
        let (piece, u) = loop {
            let piece = self.path.pieces.get(self.piece)?;
            let u = piece.project(pose.x, pose.y);
            if u < piece.length {
                break (piece, u.max(0.0));
            }
            self.piece += 1;
        };
        let on_path = piece.at(u);
        let (dx, dy) = (pose.x - on_path.x, pose.y - on_path.y);
        let lateral = -dx * on_path.theta.sin() + dy * on_path.theta.cos();
        let heading = wrap(pose.theta - on_path.theta);
        let l = self.lambda;
        let curvature = piece.curvature - 2.0 * l * heading.sin() - l * l * lateral;
        Some(self.carriage_for(curvature))
    }

    /// The d at which the steering turns on `curvature`, within the travel.
    fn carriage_for(&self, curvature: f64) -> f64 {
        let d = self.steering.carriage_for_curvature(curvature);
        d.clamp(-self.d_max, self.d_max)
    }
}
