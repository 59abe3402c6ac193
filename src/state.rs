//! The one record both models produce per logged sample; comparison and
//! logging only ever see this. Angles follow [`crate::frames`].

use serde::{Deserialize, Serialize};

/// The robot's state at one instant; logged as is (its Foxglove schema,
/// `State`, is derived from this struct). Read back (the second engine's
/// samples, [`crate::mujoco`]) with the fields it lacks at zero.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, foxglove::Encode)]
#[serde(default, deny_unknown_fields)]
pub struct State {
    /// Simulated time \[s\].
    pub t: f64,
    /// Shaft midpoint, world x \[m\].
    pub x: f64,
    /// Shaft midpoint, world y \[m\].
    pub y: f64,
    /// Heading θ: rotation of the rolling direction about world z \[rad\], unwrapped.
    pub theta: f64,
    /// Tilt β of the shaft, positive when wheel 1 (−y) is higher (eq. 3.1) \[rad\].
    pub beta: f64,
    /// Height of the shaft midpoint above the ground \[m\].
    pub height: f64,
    /// Wheel rotation φ about the shaft axis, positive rolling forward, unwrapped \[rad\].
    pub phi: f64,
    /// Motor angle α: frame relative to shaft, positive swinging the pendulum forward \[rad\].
    pub alpha: f64,
    /// Pendulum angle γ from straight down, positive ahead of the shaft (γ = α − φ) \[rad\].
    pub gamma: f64,
    /// Carriage position d along the shaft, positive towards wheel 2 \[m\].
    pub d: f64,
    /// Effective radius of wheel 1: height of its hub centre above the ground \[m\].
    pub r1: f64,
    /// Effective radius of wheel 2 \[m\].
    pub r2: f64,
    /// Wheel 1's spring length: its leader foot's extension from the hub \[m\].
    pub q1: f64,
    /// Wheel 2's spring length \[m\].
    pub q2: f64,
    /// Ground reaction on wheel 1 \[N\].
    pub load1: f64,
    /// Ground reaction on wheel 2 \[N\].
    pub load2: f64,
    /// Feet of wheel 1 in contact with the ground.
    pub contacts1: u32,
    /// Feet of wheel 2 in contact with the ground.
    pub contacts2: u32,
    /// Largest tangential speed of a contact point of wheel 1 \[m/s\].
    pub slip1: f64,
    /// Largest tangential speed of a contact point of wheel 2 \[m/s\].
    pub slip2: f64,
    /// Wheel 1's traction use: its ground friction along the heading over
    /// what Coulomb allows, |Σ f_t·ĥ| / Σ μ·f_n \[-\]; at 1 the wheel slides
    /// or spins. (Along the shaft the two wheels' feet carry an internal
    /// prestress up to μ·f_n at rest, which the heading component leaves out.)
    pub grip1: f64,
    /// Wheel 2's traction use \[-\].
    pub grip2: f64,
    /// Lateral (centripetal) acceleration v·θ̇ over the tip-over limit
    /// g·(ls/2)/h, h the robot's centre-of-mass height \[-\]: at 1 the
    /// robot tips onto its outer wheel.
    pub lateral: f64,
    /// Foot-landing frequency N·|φ̇|/2π over the natural frequency of the
    /// robot on its wheel springs, √(2k/(M1 + M2))/2π \[-\]: above 1 the
    /// springs cannot follow the load foot by foot (no quasi-static radii).
    pub landing: f64,
    /// Kinetic energy \[J\].
    pub kinetic: f64,
    /// Potential energy: gravity (from z = 0) plus springs \[J\].
    pub potential: f64,
    /// Motor torque \[N·m\].
    pub motor_torque: f64,
    /// Work done by the motor since t = 0 \[J\].
    pub motor_work: f64,
    /// Work done by the carriage servo since t = 0 \[J\]; 0 for the reduced
    /// models, whose d(t) is prescribed.
    pub carriage_work: f64,
    /// Work done by a push on the multibody since t = 0 \[J\] (0 without one).
    pub push_work: f64,
    /// Multibody: largest |q_foot − q_leader| over all feet \[m\]; 0 for the reduced models.
    pub coupling_error: f64,
    /// Reduced models: largest violation |C_i| of the velocity constraints
    /// (m/s for C1, C2; rad/s for C3); 0 for the multibody.
    pub constraint_error: f64,
}
