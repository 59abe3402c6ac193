//! The multibody's energy books: where the energy went between two samples
//! of a run, and divergence by that balance (a run that creates energy beyond
//! what the servos put in has blown up, even while its state is still finite).

use crate::error::Error;
use crate::state::State;
use serde::Serialize;

/// Where the multibody's energy went between two samples: motor, carriage
/// and push work against the change of kinetic + potential energy; the rest was
/// dissipated (foot damping, contact, friction).
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct EnergyAudit {
    /// Motor work \[J\].
    pub motor_work: f64,
    /// Carriage servo work \[J\].
    pub carriage_work: f64,
    /// Work of a push \[J\].
    #[serde(default)]
    pub push_work: f64,
    /// Δ(T + V) \[J\].
    pub energy_change: f64,
    /// motor + carriage work − Δ(T + V) \[J\] (≥ 0 for a passive system).
    pub dissipated: f64,
}

impl EnergyAudit {
    /// The books from sample `a` to the later sample `b` of one run.
    pub fn between(a: &State, b: &State) -> Self {
        let motor_work = b.motor_work - a.motor_work;
        let carriage_work = b.carriage_work - a.carriage_work;
        let push_work = b.push_work - a.push_work;
        let energy_change = b.kinetic + b.potential - a.kinetic - a.potential;
        Self {
            motor_work,
            carriage_work,
            push_work,
            energy_change,
            dissipated: motor_work + carriage_work + push_work - energy_change,
        }
    }
}

/// Energy the multibody may create before it counts as diverged: a floor
/// plus a fraction of the gross work through the servos. The servos' work is
/// what Rapier applied, substep by substep (Rapier patch 5), so the books are
/// off only by the integrator's own energy error, first order in the substep:
/// 0.3 % of the work on the driven pendulum at the default step
/// (`tests/suite/multibody_energy.rs`), and no catalog run creates energy (each
/// dissipates ≥ 14 mJ). A blow-up creates energy without bound.
const ENERGY_CREATED_LIMIT: (f64, f64) = (0.05, 0.05);

/// Checks that the energy created since the first sample, −dissipated in its
/// [`EnergyAudit`], stays within [`ENERGY_CREATED_LIMIT`].
#[derive(Debug, Clone)]
pub struct EnergyGuard {
    first: State,
    /// Gross servo work so far, Σ|ΔW| \[J\].
    gross: f64,
    /// Servo work at the last sample booked \[J\].
    booked: f64,
}

impl EnergyGuard {
    /// Starts the books at the first sample.
    pub fn new(first: &State) -> Self {
        Self {
            first: *first,
            gross: 0.0,
            booked: first.motor_work + first.carriage_work + first.push_work,
        }
    }

    /// Books sample `s` (in time order); a [`Error::Diverged`] once the run
    /// has created more energy than the limit allows.
    pub fn check(&mut self, s: &State) -> Result<(), Error> {
        let work = s.motor_work + s.carriage_work + s.push_work;
        self.gross += (work - self.booked).abs();
        self.booked = work;
        let created = -EnergyAudit::between(&self.first, s).dissipated;
        if created > ENERGY_CREATED_LIMIT.0 + ENERGY_CREATED_LIMIT.1 * self.gross {
            return Err(Error::Diverged {
                time: s.t,
                message: format!(
                    "energy grew by {created:.3} J more than the motor, carriage and any push put in"
                ),
            });
        }
        Ok(())
    }
}
