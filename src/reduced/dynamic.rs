//! The dynamic disk-pendulum of thesis 4.1: a vertical disk of constant
//! radius r rolling without slip, a pendulum M2 at lp from its centre,
//! driven by the motor torque on α, steered kinematically.
//!
//! Coordinates q = (x, y, θ, φ, α): the thesis' (x, y, φ, α) plus the heading
//! θ, which the thesis "integrates kinematically" from θ̇ = κ(d)·φ̇. Here that
//! relation is a third nonholonomic constraint, next to the thesis' two:
//!
//! - C1 = ẋ·sin θ − ẏ·cos θ = 0 (no side slip),
//! - C2 = ẋ·cos θ + ẏ·sin θ − ρ(d)·φ̇ = 0 (rolling; ρ = r as printed),
//! - C3 = θ̇ − κ(d)·φ̇ = 0 (steering, [`super::steering::Steering`]),
//!
//! so all three are linear in q̇ and their forces Aᵀλ do no work: energy
//! changes only by the motor's work, which is what the energy test checks.
//! The equations of motion are the Lagrange equations with multipliers,
//! M(q)·q̈ + h(q, q̇) + ∂V/∂q = τ + Aᵀ·λ, A·q̈ = −Ȧ·q̇, with
//!
//! - T = ½M1·|v1|² + ½M2·|v2|² + ½J1·θ̇² + ½J2·φ̇² + ½J3·ω3², V = M1·g·r + M2·g·(r − lp·cos γ);
//! - p1 = (x, y, r), p2 = (x + lp·sin γ·cos θ, y + lp·sin γ·sin θ, r − lp·cos γ);
//! - M = Σ m·Jᵀ·J over the two points plus the rotational terms, and
//!   h = M2·J2ᵀ·(J̇2·q̇), the velocity-product (Coriolis and centripetal) terms
//!   of a point mass, written out in [`Dynamic::bias`].
//!
//! The variants differ in three printed formulas:
//!
//! | | `AsPrinted` (4.1) | `Derived` |
//! |---|---|---|
//! | pendulum angle | γ = α + φ ("since φ is negative") | γ = α − φ ([`crate::frames`]) |
//! | pendulum spin ω3 | α̇ (relative rate) | γ̇ = α̇ − φ̇ (absolute rate) |
//! | steering κ, rolling ρ | c1·d (c1 a length), r | the rolling cone's sin β, c2·cos²β |
//!
//! With γ = α + φ and C2 as printed, gravity on a pendulum held ahead drives
//! φ negative: the printed model rolls backwards (x decreases) — which is
//! what "φ is negative" says. J1 is the yaw inertia of the disk; the
//! pendulum's own yaw inertia is the M2·lp²·sin²γ·θ̇² in |v2|², which the
//! thesis' remark on J1 leaves out but its p2 keeps.

use super::kinetostatic::NoEquilibrium;
use super::{ReducedModel, ReducedRobot, Variant};
use crate::control::Inputs;
use crate::motion::Pose;
use crate::robot::Description;
use crate::state::State;
use nalgebra::{SMatrix, SVector};

type Mat5 = SMatrix<f64, 5, 5>;
type Vec5 = SVector<f64, 5>;

/// Indices into q.
const X: usize = 0;
const Y: usize = 1;
const THETA: usize = 2;
const PHI: usize = 3;
const ALPHA: usize = 4;

/// The state vector: q (5), q̇ (5), motor work W, path length s.
pub const N: usize = 12;
const WORK: usize = 10;
const PATH: usize = 11;

/// Rate at which velocity-constraint drift A·q̇ is pulled back to zero \[1/s\]
/// (Baumgarte): A·q̈ = −Ȧ·q̇ − b·A·q̇. On the exact solution A·q̇ = 0 and the
/// term vanishes; it only damps the integrator's round-off.
const BAUMGARTE: f64 = 10.0;

/// The 4.1 model of one variant.
#[derive(Debug, Clone, Copy)]
pub struct Dynamic {
    /// Its constants and formulas.
    pub robot: ReducedRobot,
}

impl Dynamic {
    /// The model of a robot description.
    pub fn new(description: &Description, g: f64, variant: Variant) -> Result<Self, NoEquilibrium> {
        Ok(Self {
            robot: ReducedRobot::new(description, g, variant)?,
        })
    }

    /// γ = α + σ·φ.
    fn sigma(&self) -> f64 {
        match self.robot.variant {
            Variant::AsPrinted => 1.0,
            Variant::Derived | Variant::Calibrated => -1.0,
        }
    }

    /// The pendulum angle γ at q.
    pub fn gamma(&self, q: &[f64]) -> f64 {
        q[ALPHA] + self.sigma() * q[PHI]
    }

    /// ω3 = w·q̇: the rate J3 spins at.
    fn spin(&self) -> Vec5 {
        match self.robot.variant {
            Variant::AsPrinted => Vec5::new(0.0, 0.0, 0.0, 0.0, 1.0),
            Variant::Derived | Variant::Calibrated => Vec5::new(0.0, 0.0, 0.0, self.sigma(), 1.0),
        }
    }

    /// ∂p2/∂q, the pendulum COM's Jacobian (3×5).
    fn pendulum_jacobian(&self, q: &[f64]) -> SMatrix<f64, 3, 5> {
        let lp = self.robot.body.lp;
        let (sg, cg) = self.gamma(q).sin_cos();
        let (s, c) = q[THETA].sin_cos();
        let swing = nalgebra::Vector3::new(lp * cg * c, lp * cg * s, lp * sg);
        let mut j = SMatrix::<f64, 3, 5>::zeros();
        j[(0, X)] = 1.0;
        j[(1, Y)] = 1.0;
        j[(0, THETA)] = -lp * sg * s;
        j[(1, THETA)] = lp * sg * c;
        j.set_column(PHI, &(self.sigma() * swing));
        j.set_column(ALPHA, &swing);
        j
    }

    /// M(q), the mass matrix of T = ½·q̇ᵀ·M·q̇.
    pub fn mass_matrix(&self, q: &[f64]) -> Mat5 {
        self.mass_matrix_with(&self.pendulum_jacobian(q))
    }

    /// M from the pendulum Jacobian J2 = ∂p2/∂q.
    fn mass_matrix_with(&self, j2: &SMatrix<f64, 3, 5>) -> Mat5 {
        let b = &self.robot.body;
        let mut m = b.m2 * j2.transpose() * j2;
        m[(X, X)] += b.m1;
        m[(Y, Y)] += b.m1;
        m[(THETA, THETA)] += b.j1;
        m[(PHI, PHI)] += b.j2;
        let w = self.spin();
        m + b.j3 * w * w.transpose()
    }

    /// h(q, q̇) = M2·J2ᵀ·(J̇2·q̇), where J̇2·q̇ is p2's acceleration at q̈ = 0:
    /// −lp·(sin γ·cos θ·(γ̇² + θ̇²) + 2·cos γ·sin θ·γ̇·θ̇),
    /// −lp·(sin γ·sin θ·(γ̇² + θ̇²) − 2·cos γ·cos θ·γ̇·θ̇), lp·cos γ·γ̇².
    pub fn bias(&self, q: &[f64], qd: &[f64]) -> Vec5 {
        self.bias_with(&self.pendulum_jacobian(q), q, qd)
    }

    /// h from the pendulum Jacobian J2 = ∂p2/∂q.
    fn bias_with(&self, j2: &SMatrix<f64, 3, 5>, q: &[f64], qd: &[f64]) -> Vec5 {
        let lp = self.robot.body.lp;
        let (sg, cg) = self.gamma(q).sin_cos();
        let (s, c) = q[THETA].sin_cos();
        let gd = self.gamma(qd);
        let td = qd[THETA];
        let a = nalgebra::Vector3::new(
            -lp * (sg * c * (gd * gd + td * td) + 2.0 * cg * s * gd * td),
            -lp * (sg * s * (gd * gd + td * td) - 2.0 * cg * c * gd * td),
            lp * cg * gd * gd,
        );
        self.robot.body.m2 * j2.transpose() * a
    }

    /// ∂V/∂q: only γ enters V.
    fn gravity(&self, q: &[f64]) -> Vec5 {
        let b = &self.robot.body;
        let torque = b.m2 * b.g * b.lp * self.gamma(q).sin();
        Vec5::new(0.0, 0.0, 0.0, self.sigma() * torque, torque)
    }

    /// The Lagrangian L = T − V at (q, q̇): the equations of motion are its
    /// Euler–Lagrange equations (the tests check them against it).
    pub fn lagrangian(&self, q: &[f64], qd: &[f64]) -> f64 {
        let (t, v) = self.energy(q, qd);
        t - v
    }

    /// (T, V) at (q, q̇), V from z = 0.
    pub fn energy(&self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let b = &self.robot.body;
        let qd = Vec5::from_column_slice(qd);
        let t = 0.5 * qd.dot(&(self.mass_matrix(q) * qd));
        let v = b.m1 * b.g * b.r + b.m2 * b.g * (b.r - b.lp * self.gamma(q).cos());
        (t, v)
    }

    /// M·q̈ + h + ∂V/∂q: the generalized force the motion q̈ needs.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> [f64; 5] {
        let f =
            self.mass_matrix(q) * Vec5::from_column_slice(qdd) + self.bias(q, qd) + self.gravity(q);
        f.into()
    }

    /// The constraint matrix A (rows C1, C2, C3) and Ȧ·q̇, at carriage (d, ḋ).
    pub fn constraints(
        &self,
        q: &[f64],
        qd: &[f64],
        carriage: (f64, f64),
    ) -> (SMatrix<f64, 3, 5>, [f64; 3]) {
        let (d, d_rate) = carriage;
        let (s, c) = q[THETA].sin_cos();
        let kappa = self.robot.steering.heading_rate(d);
        let rho = self.robot.steering.speed(d);
        #[rustfmt::skip]
        let a = SMatrix::<f64, 3, 5>::new(
            s, -c, 0.0, 0.0, 0.0,
            c, s, 0.0, -rho.value, 0.0,
            0.0, 0.0, 1.0, -kappa.value, 0.0,
        );
        let (xd, yd, td, pd) = (qd[X], qd[Y], qd[THETA], qd[PHI]);
        let bias = [
            td * (c * xd + s * yd),
            td * (-s * xd + c * yd) - rho.slope * d_rate * pd,
            -kappa.slope * d_rate * pd,
        ];
        (a, bias)
    }

    /// (q̈, λ) from the constrained Lagrange equations, with motor torque τ on α.
    pub fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        carriage: (f64, f64),
        tau: f64,
    ) -> Option<([f64; 5], [f64; 3])> {
        // J2 once: the mass matrix and the bias both need it.
        let j2 = self.pendulum_jacobian(q);
        let m = self.mass_matrix_with(&j2);
        let (a, a_bias) = self.constraints(q, qd, carriage);
        let drift = a * Vec5::from_column_slice(qd);
        let mut force = -self.bias_with(&j2, q, qd) - self.gravity(q);
        force[ALPHA] += tau;
        let c_rhs = -SVector::<f64, 3>::from(a_bias) - BAUMGARTE * drift;
        let (qdd, lambda) = constrained_solve(&m, &a, &force, &c_rhs)?;
        Some((qdd.into(), lambda.into()))
    }

    /// The motor torque at time t and state (q, q̇).
    fn torque(&self, t: f64, q: &[f64], qd: &[f64], inputs: &Inputs) -> f64 {
        inputs
            .law
            .gains(
                inputs.alpha.eval(t),
                self.gamma(q),
                &self.robot.body.pendulum,
            )
            .torque(q[ALPHA], qd[ALPHA])
    }
}

impl ReducedModel<N> for Dynamic {
    fn initial(&self, start: Pose, alpha: f64) -> [f64; N] {
        let mut y = [0.0; N];
        y[X] = start.x;
        y[Y] = start.y;
        y[THETA] = start.theta;
        y[ALPHA] = alpha;
        y
    }

    fn rhs(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> [f64; N] {
        let (q, qd) = (&y[0..5], &y[5..10]);
        let tau = self.torque(t, q, qd, inputs);
        let qdd = self
            .accelerations(q, qd, carriage, tau)
            .map_or([f64::NAN; 5], |(qdd, _)| qdd);
        let mut dy = [0.0; N];
        dy[0..5].copy_from_slice(qd);
        dy[5..10].copy_from_slice(&qdd);
        dy[WORK] = tau * qd[ALPHA];
        dy[PATH] = qd[X].hypot(qd[Y]);
        dy
    }

    /// A step in d changes κ and ρ at once: the constraint impulse that
    /// enforces the new constraints with the least change of kinetic energy,
    /// q̇⁺ = q̇⁻ − M⁻¹Aᵀ(A·M⁻¹·Aᵀ)⁻¹·A·q̇⁻.
    fn carriage_jump(&self, y: &[f64; N], d: f64) -> [f64; N] {
        let (q, qd) = (&y[0..5], Vec5::from_column_slice(&y[5..10]));
        let m_inv = self
            .mass_matrix(q)
            .try_inverse()
            .unwrap_or_else(Mat5::zeros);
        let (a, _) = self.constraints(q, qd.as_slice(), (d, 0.0));
        let s = a * m_inv * a.transpose();
        let Some(s_inv) = s.try_inverse() else {
            return *y;
        };
        let qd_new = qd - m_inv * a.transpose() * s_inv * a * qd;
        let mut out = *y;
        out[5..10].copy_from_slice(qd_new.as_slice());
        out
    }

    fn heading(&self, y: &[f64; N]) -> f64 {
        y[THETA]
    }

    fn path(&self, y: &[f64; N]) -> f64 {
        y[PATH]
    }

    fn record(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> State {
        let (q, qd) = (&y[0..5], &y[5..10]);
        let (kinetic, potential) = self.energy(q, qd);
        let tau = self.torque(t, q, qd, inputs);
        let (a, _) = self.constraints(q, qd, carriage);
        let mut state = self.robot.wheel_state(carriage.0);
        state.t = t;
        state.x = q[X];
        state.y = q[Y];
        state.theta = q[THETA];
        state.phi = q[PHI];
        state.alpha = q[ALPHA];
        state.gamma = self.gamma(q);
        state.d = carriage.0;
        state.kinetic = kinetic;
        state.potential = potential;
        state.motor_torque = tau;
        state.motor_work = y[WORK];
        state.constraint_error = (a * Vec5::from_column_slice(qd)).amax();
        state
    }
}

/// Solves the constrained equations `M·q̈ − Aᵀ·λ = f`, `A·q̈ = c` by the Schur
/// complement: with `Y = M⁻¹·Aᵀ` and `u = M⁻¹·f` (M symmetric positive
/// definite, by Cholesky), `(A·Y)·λ = c − A·u` and `q̈ = u + Y·λ`. None when M
/// or `A·M⁻¹·Aᵀ` is not positive definite (A of deficient rank).
fn constrained_solve(
    m: &Mat5,
    a: &SMatrix<f64, 3, 5>,
    f: &Vec5,
    c: &SVector<f64, 3>,
) -> Option<(Vec5, SVector<f64, 3>)> {
    let m = m.cholesky()?;
    let y = m.solve(&a.transpose());
    let u = m.solve(f);
    let lambda = (a * y).cholesky()?.solve(&(c - a * u));
    Some((u + y * lambda, lambda))
}
