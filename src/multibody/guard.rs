//! Divergence by the energy balance: a run that creates energy beyond what
//! the servos put in has blown up, even while its state is still finite.

use crate::error::Error;
use crate::state::State;

/// Energy the multibody may create before it counts as diverged: a floor
/// plus a fraction of the gross work through the servos. The audit books each
/// servo's force once per step while Rapier applies it per substep, an error
/// that grows with the power through the motor (measured: 0.55 J of 1.2 J
/// gross at α̇_d = 10 rad/s); a blow-up creates energy without bound.
pub const ENERGY_CREATED_LIMIT: (f64, f64) = (0.5, 0.5);

/// Checks ΔT + ΔV − W_servos ≤ [`ENERGY_CREATED_LIMIT`] at each sample.
#[derive(Debug, Clone)]
pub struct EnergyGuard {
    energy0: f64,
    gross: f64,
    booked: f64,
}

impl EnergyGuard {
    /// Starts the books at the first sample.
    pub fn new(first: &State) -> Self {
        Self {
            energy0: first.kinetic + first.potential,
            gross: 0.0,
            booked: first.motor_work + first.carriage_work,
        }
    }

    /// Books sample `s` (in time order); a [`Error::Diverged`] once the run
    /// has created more energy than the limit allows.
    pub fn check(&mut self, s: &State) -> Result<(), Error> {
        let work = s.motor_work + s.carriage_work;
        self.gross += (work - self.booked).abs();
        self.booked = work;
        let created = s.kinetic + s.potential - self.energy0 - work;
        if created > ENERGY_CREATED_LIMIT.0 + ENERGY_CREATED_LIMIT.1 * self.gross {
            return Err(Error::Diverged {
                time: s.t,
                message: format!(
                    "energy grew by {created:.3} J more than the motor and carriage put in"
                ),
            });
        }
        Ok(())
    }
}
