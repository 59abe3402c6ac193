//! The multibody's step and its sensing: the robot driven by the shared
//! controllers, one step at a time, sensed into [`State`] records.

use super::start::{put_on_ground, rest_pose};
use super::{EnergyGuard, Settings};

use crate::control::{Inputs, Pendulum, Push, ServoGains};
use crate::error::Error;
use crate::frames;
use crate::robot::{load_urdf_str, Description, LoadOptions, LoadedRobot};
use crate::state::State;
use crate::tracking::Tracker;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

struct Wheel {
    hub: RigidBodyHandle,
    /// Index into `robot.joints` of each foot's joint; the leader first.
    feet: Vec<usize>,
}

/// A joint a servo drives (the motor, the carriage): its handle, axis and
/// effort limit, copied out of [`LoadedJoint`] so the step loop needs no
/// lookup or allocation, and the servo's books.
#[derive(Clone, Copy)]
struct Actuated {
    index: usize,
    handle: MultibodyJointHandle,
    axis: JointAxis,
    /// The gains applied during the current step.
    gains: ServoGains,
    /// The effort (N·m or N) the servo applied over the last step.
    applied: f64,
    /// Work done since t = 0 \[J\].
    work: f64,
}

impl Actuated {
    /// Sets Rapier's implicit joint motor to `gains` for the coming step.
    fn command(&mut self, joints: &mut MultibodyJointSet, gains: ServoGains) {
        self.gains = gains;
        if let Some((mb, link)) = joints.get_mut(self.handle) {
            let data = &mut mb.link_mut(link).expect("actuated link").joint.data;
            data.set_motor(
                self.axis,
                gains.target,
                gains.target_rate,
                gains.stiffness,
                gains.damping,
            );
        }
    }

    /// Books the step just taken from what Rapier wrote back to the joint's
    /// motor (Rapier patch 5): its work over the step, the sum over the
    /// substeps of its impulse times the joint displacement it drove, and the
    /// effort it applied in the last substep, impulse / substep (the row's
    /// impulse acts on the joint with the opposite sign). Returns the joint's
    /// (position, rate).
    fn book(&mut self, robot: &LoadedRobot, substep: f64) -> (f64, f64) {
        let joint = &robot.joints[self.index];
        let (position, rate) = (robot.joint_position(joint), robot.joint_velocity(joint));
        if let Some((mb, link)) = robot.world.multibody_joints.get(self.handle) {
            let motor =
                &mb.link(link).expect("actuated link").joint.data.motors[self.axis as usize];
            self.applied = -motor.impulse / substep;
            self.work += motor.work;
        }
        (position, rate)
    }
}

/// A contact pair's friction impulse (world frame) and normal impulse in
/// the step's last substep, as Rapier keeps them to warm-start the next.
fn last_substep_impulses(pair: &ContactPair) -> (Vector, f64) {
    let (mut tangent, mut normal) = (Vector::ZERO, 0.0);
    for m in pair.solver_manifolds() {
        for p in &m.points {
            tangent += p.data.warmstart_tangent_world;
            normal += p.data.warmstart_impulse;
        }
    }
    (tangent, normal)
}

/// A wheel's traction use |Σ f_t·ĥ| / Σ μ·f_n ([`State::grip1`]); 0 without a normal force.
fn traction_use((along, limit): (f64, f64)) -> f64 {
    if limit > 0.0 {
        along.abs() / limit
    } else {
        0.0
    }
}

/// The robot simulated as a Rapier multibody on flat ground.
pub struct MultibodySim {
    robot: LoadedRobot,
    /// What the URDF says the robot is.
    pub description: Description,
    settings: Settings,
    /// Gravity \[m/s²\], the robot's.
    g: f64,
    inputs: Inputs,
    wheels: [Wheel; 2],
    collider_wheel: HashMap<ColliderHandle, usize>,
    ground: ColliderHandle,
    motor: Actuated,
    carriage: Actuated,
    shaft: RigidBodyHandle,
    pendulum: Vec<usize>,
    pendulum_model: Pendulum,
    tracker: Option<Tracker>,
    push: Option<Push>,
    /// The push's work since t = 0 \[J\].
    push_work: f64,
    t: f64,
    phi: f64,
    phi_raw: f64,
    theta: f64,
    theta_raw: f64,
}

impl MultibodySim {
    /// Loads the URDF text (`file` names it in errors), puts the robot on the
    /// ground in its static stance under gravity `g`, and sets up the controllers.
    pub fn new(
        urdf: &str,
        file: &str,
        settings: Settings,
        g: f64,
        inputs: Inputs,
    ) -> Result<Self, Error> {
        let robot = load_urdf_str(urdf, file, &LoadOptions::default())?;
        let description = Description::from_loaded(&robot, file)?;
        Self::from_loaded(robot, description, settings, g, inputs)
    }

    /// As [`Self::new`], from a robot fresh from the loader (zero configuration)
    /// and its description.
    pub fn from_loaded(
        mut robot: LoadedRobot,
        description: Description,
        settings: Settings,
        g: f64,
        inputs: Inputs,
    ) -> Result<Self, Error> {
        let d = &description;
        let rest = rest_pose(d, g)?;
        robot.set_root_pose(Pose::from_translation(Vector::new(
            0.0,
            0.0,
            rest.r1 + 1e-5,
        )));

        let parts = &d.parts;
        let mut disp = vec![0.0; robot.ndofs()];
        let mut wheels = Vec::new();
        let mut collider_wheel = HashMap::new();
        for (w, (&hub, feet)) in parts.hubs.iter().zip(&parts.feet).enumerate() {
            for &j in feet {
                disp[robot.joints[j].dof] = rest.q1;
                let body = robot.links[robot.joints[j].child].body;
                for &c in robot.world.bodies[body].colliders() {
                    collider_wheel.insert(c, w);
                }
            }
            let hub = robot.links[hub].body;
            wheels.push(Wheel {
                hub,
                feet: feet.clone(),
            });
        }
        robot.displace(&disp);

        let ground = put_on_ground(&mut robot, &settings, g);
        roll(&mut robot, settings.start_rate, rest.r1);

        let actuated = |robot: &mut LoadedRobot, index: usize, axis: JointAxis| {
            let joint = &robot.joints[index];
            let (handle, effort) = (joint.handle, joint.effort);
            // Rapier's motor clamps its impulse to effort · substep.
            let (mb, link) = robot
                .world
                .multibody_joints
                .get_mut(handle)
                .expect("actuated joint");
            let data = &mut mb.link_mut(link).expect("actuated link").joint.data;
            data.set_motor_model(axis, MotorModel::ForceBased);
            data.set_motor_max_force(axis, effort);
            Actuated {
                index,
                handle,
                axis,
                gains: ServoGains::default(),
                applied: 0.0,
                work: 0.0,
            }
        };
        let motor = actuated(&mut robot, parts.motor, JointAxis::AngX);
        let carriage = actuated(&mut robot, parts.carriage, JointAxis::LinX);
        let shaft = robot.links[robot.root].body;
        let motor_link = robot.joints[motor.index].child;
        let pendulum = (0..robot.links.len())
            .filter(|&l| robot.in_subtree(l, motor_link))
            .collect();
        let pendulum_model = description.pendulum(g);
        let mut wheels = wheels.into_iter();
        let (w1, w2) = (
            wheels.next().expect("wheel 1"),
            wheels.next().expect("wheel 2"),
        );
        let mut sim = Self {
            robot,
            description,
            settings,
            g,
            inputs,
            wheels: [w1, w2],
            collider_wheel,
            ground,
            motor,
            carriage,
            shaft,
            pendulum,
            pendulum_model,
            tracker: None,
            push: None,
            push_work: 0.0,
            t: 0.0,
            phi: 0.0,
            phi_raw: 0.0,
            theta: 0.0,
            theta_raw: 0.0,
        };
        sim.phi_raw = sim.raw_phi();
        sim.theta_raw = frames::heading(sim.shaft_axis());
        sim.theta = sim.theta_raw;
        Ok(sim)
    }

    /// Advances one time step; non-finite state is an error carrying the time.
    pub fn step(&mut self) -> Result<(), Error> {
        self.apply_controls();
        // Rapier asserts on the NaN of a blown-up state (a clamp in its joint
        // motors) in the middle of a step; that is a divergence, not a crash.
        let world = &mut self.robot.world;
        if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| world.step())).is_err() {
            return Err(Error::Diverged {
                time: self.t,
                message: "Rapier stopped on a non-finite state within the step".into(),
            });
        }
        if let Some(push) = self.push {
            // τ·ω_z over the step, at the torque it applied.
            let wz = self.robot.world.bodies[self.shaft].angvel().z;
            self.push_work += push.torque_at(self.t) * wz * self.settings.dt;
        }
        self.t += self.settings.dt;
        let a = self.shaft_axis();
        let raw = self.raw_phi();
        self.phi = frames::unwrap(self.phi, self.phi_raw, raw);
        self.phi_raw = raw;
        let heading = frames::heading(a);
        self.theta = frames::unwrap(self.theta, self.theta_raw, heading);
        self.theta_raw = heading;
        let substep = self.settings.dt / self.settings.solver_iterations as f64;
        let (alpha, _) = self.motor.book(&self.robot, substep);
        self.carriage.book(&self.robot, substep);
        let shaft = &self.robot.world.bodies[self.shaft];
        let velocities = self.robot.multibody().generalized_velocity();
        if !(shaft.translation().is_finite()
            && alpha.is_finite()
            && velocities.iter().all(|v| v.is_finite()))
        {
            return Err(Error::Diverged {
                time: self.t,
                message: "the shaft's pose, the motor angle or a joint rate became non-finite"
                    .into(),
            });
        }
        Ok(())
    }

    /// Closes the loop: from now on, at every sample of [`Self::run`], the
    /// tracker sets the carriage target from the sensed pose (the run's own
    /// frame: it starts at the origin, heading 0), and the run ends once the
    /// tracker is done.
    pub fn track(&mut self, tracker: Tracker) {
        self.tracker = Some(tracker);
    }

    /// Pushes the robot as `push` says, from now on.
    pub fn push(&mut self, push: Push) {
        self.push = Some(push);
    }

    /// Runs until time `t_end` (or until the tracker is done), calling
    /// `sample` with the simulation and its state every `every` steps (and at
    /// the start); stops with [`Error::Diverged`] when a step does, or when a
    /// sample (already passed to `sample`) fails the [`EnergyGuard`].
    pub fn run(
        &mut self,
        t_end: f64,
        every: usize,
        mut sample: impl FnMut(&Self, &State),
    ) -> Result<(), Error> {
        let first = self.state();
        let mut guard = EnergyGuard::new(&first);
        sample(self, &first);
        if !self.control(&first) {
            return Ok(());
        }
        let steps = ((t_end - self.t) / self.settings.dt).round() as usize;
        for k in 1..=steps {
            self.step()?;
            if k % every.max(1) == 0 {
                let s = self.state();
                sample(self, &s);
                guard.check(&s)?;
                if !self.control(&s) {
                    break;
                }
            }
        }
        Ok(())
    }

    /// The tracker's tick at state `s`: retargets the carriage; false once
    /// the tracker is done (true without one).
    fn control(&mut self, s: &State) -> bool {
        let Some(tracker) = self.tracker.as_mut() else {
            return true;
        };
        let pose = crate::motion::Pose {
            x: s.x,
            y: s.y,
            theta: s.theta,
        };
        match tracker.set_point(pose) {
            Some(d) => {
                self.inputs.carriage.retarget(s.t, d);
                true
            }
            None => false,
        }
    }

    /// Sets the motor and carriage servos for the step starting at the current time.
    fn apply_controls(&mut self) {
        let t = self.t;
        let motor = self.inputs.law.gains(
            self.inputs.alpha.eval(t),
            self.gamma(),
            &self.pendulum_model,
        );
        let carriage = ServoGains::carriage(
            self.description.m2,
            self.settings.carriage_w,
            self.inputs.carriage.eval(t),
        );
        let joints = &mut self.robot.world.multibody_joints;
        self.motor.command(joints, motor);
        self.carriage.command(joints, carriage);
        if let Some(push) = self.push {
            let shaft = &mut self.robot.world.bodies[self.shaft];
            shaft.reset_torques(false);
            shaft.add_torque(Vector::Z * push.torque_at(t), true);
        }
    }

    fn shaft_axis(&self) -> Vector {
        let rot = self.robot.world.bodies[self.shaft].rotation();
        *rot * Vector::Y
    }

    fn raw_phi(&self) -> f64 {
        let rot = self.robot.world.bodies[self.shaft].rotation();
        frames::angle_about_shaft(self.shaft_axis(), *rot * Vector::Z)
    }

    /// γ: the angle of the pendulum's COM from straight down, positive ahead.
    fn gamma(&self) -> f64 {
        let bodies = &self.robot.world.bodies;
        let (mut m, mut c) = (0.0, Vector::ZERO);
        for &l in &self.pendulum {
            let b = &bodies[self.robot.links[l].body];
            m += b.mass();
            c += b.mass() * b.center_of_mass();
        }
        let v = c / m - bodies[self.shaft].translation();
        frames::pendulum_angle(frames::angle_about_shaft(self.shaft_axis(), v))
    }

    /// v·θ̇ over the tip-over limit g·(ls/2)/h ([`State::lateral`]): the
    /// shaft's horizontal speed times its yaw rate, h the height of the
    /// robot's centre of mass.
    fn lateral_ratio(&self) -> f64 {
        let bodies = &self.robot.world.bodies;
        let shaft = &bodies[self.shaft];
        let (v, wz) = (shaft.linvel(), shaft.angvel().z);
        let (mut m, mut mz) = (0.0, 0.0);
        for link in &self.robot.links {
            let b = &bodies[link.body];
            m += b.mass();
            mz += b.mass() * b.center_of_mass().z;
        }
        let h = (mz / m).max(f64::MIN_POSITIVE);
        v.x.hypot(v.y) * wz.abs() * h / (self.g * self.description.ls / 2.0)
    }

    /// N·|φ̇| over the robot's bounce frequency on its springs, √(2k/(M1 + M2))
    /// ([`State::landing`]); φ̇ is the shaft's spin about its own axis.
    fn landing_ratio(&self) -> f64 {
        let d = &self.description;
        let spin = self.robot.world.bodies[self.shaft]
            .angvel()
            .dot(self.shaft_axis());
        let bounce = (2.0 * d.k / (d.m1 + d.m2)).sqrt();
        f64::from(d.feet) * spin.abs() / bounce
    }

    /// The loaded robot (its link poses, for a [`LinkTrack`]).
    pub fn robot(&self) -> &LoadedRobot {
        &self.robot
    }

    /// Senses the current state.
    pub fn state(&self) -> State {
        let world = &self.robot.world;
        let bodies = &world.bodies;
        let shaft = &bodies[self.shaft];
        let a = self.shaft_axis();
        let p = shaft.translation();
        let motor = &self.robot.joints[self.motor.index];
        let carriage = &self.robot.joints[self.carriage.index];
        let dt = self.settings.dt;

        // Ground reactions, contact counts and slip per wheel.
        let mut load = [0.0; 2];
        let mut contacts = [0u32; 2];
        let mut slip = [0.0f64; 2];
        let mut traction = [(0.0, 0.0); 2];
        let ahead = Vector::new(self.theta.cos(), self.theta.sin(), 0.0);
        for pair in world.narrow_phase.contact_pairs_with(self.ground) {
            // Rapier's impulses act on the pair's first collider: `on_foot`
            // turns them onto the foot.
            let (other, on_foot) = if pair.collider1 == self.ground {
                (pair.collider2, -1.0)
            } else {
                (pair.collider1, 1.0)
            };
            let Some(&w) = self.collider_wheel.get(&other) else {
                continue;
            };
            if !pair.has_any_active_contact() {
                continue;
            }
            let impulse = pair.total_impulse();
            let force = impulse.z.abs() / dt;
            load[w] += force;
            if force > 0.0 {
                contacts[w] += 1;
            }
            let collider = &world.colliders[other];
            let (tangent, normal) = last_substep_impulses(pair);
            traction[w].0 += on_foot * tangent.dot(ahead);
            traction[w].1 += normal * collider.friction();
            if let Some(body) = collider.parent() {
                let b = &bodies[body];
                let ball = collider.position().translation;
                let radius = collider.shape().as_ball().map_or(0.0, |b| b.radius);
                let v = b.velocity_at_point(ball - Vector::Z * radius);
                slip[w] = slip[w].max((v.x * v.x + v.y * v.y).sqrt());
            }
        }

        let (kinetic, potential) = self.robot.energies(self.settings.gravity(self.g));
        let q = |w: usize| {
            self.robot
                .joint_position(&self.robot.joints[self.wheels[w].feet[0]])
        };
        let (q1, q2) = (q(0), q(1));
        let mut coupling_error = 0.0f64;
        for (w, wheel) in self.wheels.iter().enumerate() {
            let lead = if w == 0 { q1 } else { q2 };
            for &j in &wheel.feet[1..] {
                coupling_error = coupling_error
                    .max((self.robot.joint_position(&self.robot.joints[j]) - lead).abs());
            }
        }
        let alpha = self.robot.joint_position(motor);
        let beta = frames::tilt(a);
        State {
            t: self.t,
            x: p.x,
            y: p.y,
            theta: self.theta,
            beta,
            height: p.z,
            phi: self.phi,
            alpha,
            gamma: self.gamma(),
            d: self.robot.joint_position(carriage),
            // In-plane distance from hub to ground, the thesis' wheel radius (see kinetostatic).
            r1: bodies[self.wheels[0].hub].translation().z / beta.cos(),
            r2: bodies[self.wheels[1].hub].translation().z / beta.cos(),
            q1,
            q2,
            load1: load[0],
            load2: load[1],
            contacts1: contacts[0],
            contacts2: contacts[1],
            slip1: slip[0],
            slip2: slip[1],
            grip1: traction_use(traction[0]),
            grip2: traction_use(traction[1]),
            lateral: self.lateral_ratio(),
            landing: self.landing_ratio(),
            kinetic,
            potential,
            motor_torque: self.motor.applied,
            motor_work: self.motor.work,
            carriage_work: self.carriage.work,
            push_work: self.push_work,
            coupling_error,
            constraint_error: 0.0,
        }
    }
}

/// Sets the robot rolling ahead (+x) at wheel rate `rate` about the ground
/// point under its shaft, `height` above it: the root's velocity
/// (rate·height, 0, 0) and its angular velocity (0, rate, 0), every joint at
/// rest relative to it; each link's body moves with it.
fn roll(robot: &mut LoadedRobot, rate: f64, height: f64) {
    if rate == 0.0 {
        return;
    }
    let omega = Vector::new(0.0, rate, 0.0);
    let hub_velocity = Vector::new(rate * height, 0.0, 0.0);
    let links: Vec<_> = robot.links.iter().map(|l| l.body).collect();
    let hub = robot.world.bodies[robot.links[robot.root].body].translation();
    let (mb, bodies) = robot.multibody_and_bodies_mut();
    let mut v = mb.generalized_velocity_mut();
    v.fill(0.0);
    v[0] = hub_velocity.x;
    v[4] = rate;
    for body in links {
        let b = &mut bodies[body];
        let at = b.center_of_mass() - hub;
        b.set_linvel(hub_velocity + omega.cross(at), true);
        b.set_angvel(omega, true);
    }
}
