//! What a run reports as it goes: the fraction done (progress bars) and,
//! for a live viewer (`validate --live`), each sample of the multibody.

use crate::multibody::LinkTrack;
use crate::state::State;

/// A running job's or run's report of itself.
pub trait Progress: Sync {
    /// `fraction` of it done, from 0 to 1.
    fn done(&self, fraction: f64);

    /// The multibody's sample `s`, with `links` ending at it, in the
    /// multibody's own frame (from the origin, heading 0). Default: nothing.
    fn sample(&self, _s: &State, _links: &LinkTrack) {}
}

/// A closure of the fraction done is a progress that ignores samples.
impl<F: Fn(f64) + Sync> Progress for F {
    fn done(&self, fraction: f64) {
        self(fraction)
    }
}
