//! Where a run starts: the ground under the robot with the solver's settings,
//! the robot's rest pose on two feet, and the servos' gains.

use super::Settings;
use crate::control::ServoGains;
use crate::error::Error;
use crate::reduced::kinetostatic::{Equilibrium, Kinetostatic, Stance};
use crate::robot::{Description, LoadedRobot};
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

/// The stance every run starts in (DESIGN.md): each wheel on two feet at ±π/N
/// (the generator's foot angles), eq. 3.1–3.5 stance-aware at d = 0, γ = 0.
pub fn rest_pose(d: &Description, g: f64) -> Result<Equilibrium, Error> {
    let stance = Stance::TwoFeet {
        feet: d.feet,
        foot_radius: d.foot_radius,
    };
    Kinetostatic::from_description(d, g)
        .solve(0.0, 0.0, stance)
        .map_err(|e| Error::CannotStand {
            message: e.to_string(),
        })
}

/// The two servos' gains (K, D) under `law`, `settings` and gravity `g`, as the multibody
/// applies them and as the second engine's PD actuators take them
/// ([`crate::mujoco`]): the motor's ([`crate::control::MotorLaw::gains`]) and
/// the carriage's ([`ServoGains::carriage`]).
pub fn servo_gains(
    d: &Description,
    law: crate::control::MotorLaw,
    settings: &Settings,
    g: f64,
) -> serde_json::Value {
    let motor = law.gains((0.0, 0.0, 0.0), 0.0, &d.pendulum(g));
    let carriage = ServoGains::carriage(d.m2, settings.carriage_w, (0.0, 0.0));
    serde_json::json!({
        (crate::robot::MOTOR): [motor.stiffness, motor.damping],
        (crate::robot::CARRIAGE_SLIDE): [carriage.stiffness, carriage.damping],
    })
}

/// Lays flat ground under `robot` (its top face at z = 0) and sets gravity, the
/// step, the solver and the contact and limit softness of `settings`;
/// returns the ground's collider.
pub fn put_on_ground(robot: &mut LoadedRobot, settings: &Settings, g: f64) -> ColliderHandle {
    let ground_body = robot.world.insert_body(RigidBodyBuilder::fixed());
    let ground = robot.world.insert_collider(
        ColliderBuilder::cuboid(1000.0, 1000.0, 0.5)
            .translation(Vector::new(0.0, 0.0, -0.5))
            // The ground adopts each foot's friction (URDF `<mu1>`) through the Min rule.
            .friction(f64::MAX)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0),
        Some(ground_body),
    );

    let w = &mut robot.world;
    w.gravity = settings.gravity(g);
    let p = &mut w.integration_parameters;
    p.dt = settings.dt;
    p.num_solver_iterations = settings.solver_iterations;
    p.num_internal_pgs_iterations = settings.pgs_iterations();
    p.static_contact_softness.natural_frequency = settings.contact_frequency;
    p.contact_softness.natural_frequency = settings.contact_frequency;
    p.normalized_allowed_linear_error = settings.allowed_penetration;
    p.contact_recycling = false;

    let limit_softness = SpringCoefficients::new(settings.limit_frequency, 1.0);
    for joint in &robot.joints {
        if let Some((mb, link)) = robot.world.multibody_joints.get_mut(joint.handle) {
            let data = &mut mb.link_mut(link).expect("joint's link").joint.data;
            data.softness = limit_softness;
        }
    }
    ground
}
