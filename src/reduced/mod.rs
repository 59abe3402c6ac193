//! The thesis' reduced models (ch. 3–5), each in two named variants:
//! [`Variant::AsPrinted`] takes the thesis' formulas literally,
//! [`Variant::Derived`] re-derives them from the same assumptions (every
//! correction is documented where it is made). Both run from the same
//! [`crate::robot::Description`] as the multibody.
//!
//! - [`kinetostatic`]: eq. 3.1–3.5 and their linearisation (3.1–3.2).
//! - [`steering`]: turning radius and heading rate of the rolling cone (3.2).
//! - [`dynamic`]: the disk-pendulum with nonholonomic constraints (4.1).
//! - [`planar`]: the simplified planar model of 5.2.2.
//! - [`ode`]: the Dormand–Prince integrator both dynamic models run on.

pub mod dynamic;
pub mod kinetostatic;
mod model;
pub mod ode;
pub mod planar;
pub mod run;
pub mod steering;

pub use model::{DiskPendulum, ReducedModel, ReducedRobot, Variant};
