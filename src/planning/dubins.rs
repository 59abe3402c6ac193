//! Dubins shortest paths (thesis ch. 5) through the `dubins_paths` crate:
//! the shortest of the six words LSL, LSR, RSL, RSR, RLR, LRL between two
//! poses for a turning radius ρ, turned into [`Command`]s.

use crate::motion::Command;
use crate::motion::Pose;
use dubins_paths::f64::{DubinsPath, PosRot};
use dubins_paths::SegmentType;
use serde::Serialize;

/// One segment of a Dubins path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// 'L' (left turn), 'S' (straight) or 'R' (right turn).
    pub kind: char,
    /// Arc length \[m\].
    pub length: f64,
}

/// A shortest path and the commands that drive it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DubinsPlan {
    /// The word, e.g. "LSL".
    pub word: String,
    /// Its three segments.
    pub segments: Vec<Segment>,
    /// Total length \[m\].
    pub length: f64,
    /// The turning radius it was planned for \[m\].
    pub radius: f64,
    /// Turn by length/ρ (signed: left positive), straight by length; empty
    /// segments are dropped.
    pub commands: Vec<Command>,
}

pub use crate::error::NoPath;

/// The shortest Dubins path from `from` to `to` for turning radius `radius`.
pub fn shortest(from: Pose, to: Pose, radius: f64) -> Result<DubinsPlan, NoPath> {
    let finite = [from.x, from.y, from.theta, to.x, to.y, to.theta, radius]
        .iter()
        .all(|v| v.is_finite());
    if !finite || radius <= 0.0 {
        return Err(NoPath { radius });
    }
    let q = |p: Pose| PosRot::from_floats(p.x, p.y, p.theta);
    let path = DubinsPath::shortest_from(q(from), q(to), radius).map_err(|_| NoPath { radius })?;
    let mut segments = Vec::new();
    let mut commands = Vec::new();
    for (i, kind) in path.path_type.to_segment_types().into_iter().enumerate() {
        let length = path.segment_length(i);
        let (letter, command) = match kind {
            SegmentType::L => (
                'L',
                Command::Turn {
                    angle: length / radius,
                },
            ),
            SegmentType::R => (
                'R',
                Command::Turn {
                    angle: -length / radius,
                },
            ),
            SegmentType::S => ('S', Command::Straight { length }),
        };
        segments.push(Segment {
            kind: letter,
            length,
        });
        if length > 1e-12 {
            commands.push(command);
        }
    }
    Ok(DubinsPlan {
        word: segments.iter().map(|s| s.kind).collect(),
        segments,
        length: path.length(),
        radius,
        commands,
    })
}
