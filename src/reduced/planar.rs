//! The simplified dynamic model of thesis 5.2.2: the disk-pendulum moving in
//! one dimension, q = (φ, α), with θ, x and y then integrated kinematically
//! from φ̇ (here in the same integrator, as extra states).
//!
//! - p1 = (s, 0, r) with ṡ = ρ·φ̇, p2 = p1 + (lp·sin γ, 0, −lp·cos γ), γ = α − φ
//!   (both variants: the printed p2 uses sin(−φ + α));
//! - T = ½M1·|v1|² + ½M2·|v2|² + ½J2·φ̇² + ½J3·ω3², V = M1·g·r + M2·g·(r − lp·cos γ);
//! - θ̇ = κ(d)·φ̇, ẋ = v·φ̇·cos θ, ẏ = v·φ̇·sin θ.
//!
//! | | `AsPrinted` | `Derived` |
//! |---|---|---|
//! | pendulum spin ω3 | α̇ + φ̇ | γ̇ = α̇ − φ̇ (absolute rate of the pendulum) |
//! | rolling ρ in p1 | r | the cone's c2·cos²β ([`super::steering::Steering::speed`]) |
//! | path speed v in x, y | r/2 | ρ (the same speed the dynamics roll at) |
//! | heading rate κ | c1·d | sin β ([`super::steering::Steering`]) |
//!
//! Without the yaw terms of 4.1 (J1·θ̇², M2·lp²·sin²γ·θ̇²), `Derived` is the
//! 4.1 `Derived` model with θ̇ = 0 in its inertia: at d = 0 the two are the
//! same system, which a test checks.

use super::kinetostatic::NoEquilibrium;
use super::{ReducedModel, ReducedRobot, Variant};
use crate::control::Inputs;
use crate::motion::Pose;
use crate::robot::Description;
use crate::state::State;
use nalgebra::{Matrix2, Matrix3x2, Vector2, Vector3};

/// The state vector: φ, α, φ̇, α̇, θ, x, y, motor work W, path length s.
pub const N: usize = 9;
const PHI: usize = 0;
const ALPHA: usize = 1;
const PHI_RATE: usize = 2;
const ALPHA_RATE: usize = 3;
const THETA: usize = 4;
const X: usize = 5;
const Y: usize = 6;
const WORK: usize = 7;
const PATH: usize = 8;

/// The 5.2.2 model of one variant.
#[derive(Debug, Clone, Copy)]
pub struct Planar {
    /// Its constants and formulas.
    pub robot: ReducedRobot,
}

impl Planar {
    /// The model of a robot description.
    pub fn new(description: &Description, g: f64, variant: Variant) -> Result<Self, NoEquilibrium> {
        Ok(Self {
            robot: ReducedRobot::new(description, g, variant)?,
        })
    }

    /// ω3 = w·(φ̇, α̇).
    fn spin(&self) -> Vector2<f64> {
        match self.robot.variant {
            Variant::AsPrinted => Vector2::new(1.0, 1.0),
            Variant::Derived | Variant::Calibrated => Vector2::new(-1.0, 1.0),
        }
    }

    /// ∂v2/∂(φ̇, α̇), the pendulum COM's Jacobian, at rolling speed ρ.
    fn pendulum_jacobian(&self, gamma: f64, rho: f64) -> Matrix3x2<f64> {
        let (sg, cg) = gamma.sin_cos();
        let lp = self.robot.body.lp;
        Matrix3x2::new(rho - lp * cg, lp * cg, 0.0, 0.0, -lp * sg, lp * sg)
    }

    /// M(q) over (φ̇, α̇).
    pub fn mass_matrix(&self, gamma: f64, rho: f64) -> Matrix2<f64> {
        self.mass_matrix_with(&self.pendulum_jacobian(gamma, rho), rho)
    }

    /// M from the pendulum Jacobian J2 at rolling speed ρ.
    fn mass_matrix_with(&self, j2: &Matrix3x2<f64>, rho: f64) -> Matrix2<f64> {
        let b = &self.robot.body;
        let w = self.spin();
        let mut m = b.m2 * j2.transpose() * j2 + b.j3 * w * w.transpose();
        m[(0, 0)] += b.m1 * rho * rho + b.j2;
        m
    }

    /// (φ̈, α̈) at γ, rates (φ̇, α̇), carriage (d, ḋ) and motor torque τ.
    pub fn accelerations(
        &self,
        gamma: f64,
        rates: Vector2<f64>,
        carriage: (f64, f64),
        tau: f64,
    ) -> Option<Vector2<f64>> {
        let b = &self.robot.body;
        let rho = self.robot.steering.speed(carriage.0);
        // J2 once: the mass matrix and the bias both need it.
        let j2 = self.pendulum_jacobian(gamma, rho.value);
        let m = self.mass_matrix_with(&j2, rho.value);
        let (sg, cg) = gamma.sin_cos();
        let gamma_rate = rates[1] - rates[0];
        // Accelerations at zero (φ̈, α̈): ρ̇·φ̇ along x for both points, plus the swing's centripetal term.
        let roll = rho.slope * carriage.1 * rates[0];
        let a2 = Vector3::new(
            roll - b.lp * sg * gamma_rate * gamma_rate,
            0.0,
            b.lp * cg * gamma_rate * gamma_rate,
        );
        let bias = Vector2::new(b.m1 * rho.value * roll, 0.0) + b.m2 * j2.transpose() * a2;
        let torque = b.m2 * b.g * b.lp * sg;
        let force = Vector2::new(torque, tau - torque) - bias;
        // M is 2×2: nalgebra inverts it in closed form (a pivoted LU's solve was
        // a fifth of a plan's time, measured).
        m.try_inverse().map(|inverse| inverse * force)
    }

    fn gamma(y: &[f64; N]) -> f64 {
        y[ALPHA] - y[PHI]
    }

    fn torque(&self, t: f64, y: &[f64; N], inputs: &Inputs) -> f64 {
        inputs
            .law
            .gains(
                inputs.alpha.eval(t),
                Self::gamma(y),
                &self.robot.body.pendulum,
            )
            .torque(y[ALPHA], y[ALPHA_RATE])
    }

    /// v: the path speed per φ̇ that x and y are integrated with.
    fn path_speed(&self, d: f64) -> f64 {
        match self.robot.variant {
            Variant::AsPrinted => self.robot.body.r / 2.0,
            Variant::Derived | Variant::Calibrated => self.robot.steering.speed(d).value,
        }
    }
}

impl ReducedModel<N> for Planar {
    fn initial(&self, start: Pose, alpha: f64) -> [f64; N] {
        let mut y = [0.0; N];
        y[X] = start.x;
        y[Y] = start.y;
        y[THETA] = start.theta;
        y[ALPHA] = alpha;
        y
    }

    fn rhs(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> [f64; N] {
        let tau = self.torque(t, y, inputs);
        let rates = Vector2::new(y[PHI_RATE], y[ALPHA_RATE]);
        let acc = self
            .accelerations(Self::gamma(y), rates, carriage, tau)
            .unwrap_or(Vector2::new(f64::NAN, f64::NAN));
        let v = self.path_speed(carriage.0) * y[PHI_RATE];
        let mut dy = [0.0; N];
        dy[PHI] = y[PHI_RATE];
        dy[ALPHA] = y[ALPHA_RATE];
        dy[PHI_RATE] = acc[0];
        dy[ALPHA_RATE] = acc[1];
        dy[THETA] = self.robot.steering.heading_rate(carriage.0).value * y[PHI_RATE];
        dy[X] = v * y[THETA].cos();
        dy[Y] = v * y[THETA].sin();
        dy[WORK] = tau * y[ALPHA_RATE];
        dy[PATH] = v.abs();
        dy
    }

    fn heading(&self, y: &[f64; N]) -> f64 {
        y[THETA]
    }

    fn path(&self, y: &[f64; N]) -> f64 {
        y[PATH]
    }

    fn record(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> State {
        let b = &self.robot.body;
        let gamma = Self::gamma(y);
        let rates = Vector2::new(y[PHI_RATE], y[ALPHA_RATE]);
        let rho = self.robot.steering.speed(carriage.0).value;
        let kinetic = 0.5 * rates.dot(&(self.mass_matrix(gamma, rho) * rates));
        let mut state = self.robot.wheel_state(carriage.0);
        state.t = t;
        state.x = y[X];
        state.y = y[Y];
        state.theta = y[THETA];
        state.phi = y[PHI];
        state.alpha = y[ALPHA];
        state.gamma = gamma;
        state.d = carriage.0;
        state.kinetic = kinetic;
        state.potential = b.m1 * b.g * b.r + b.m2 * b.g * (b.r - b.lp * gamma.cos());
        state.motor_torque = self.torque(t, y, inputs);
        state.motor_work = y[WORK];
        state
    }
}
