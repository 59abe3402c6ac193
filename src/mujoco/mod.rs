//! MuJoCo as a second multibody engine, to bound the reference's own error:
//! the Rust side that finds a Python with `mujoco`, sends it the request and
//! reads its samples (`runner.rs`), and the Python runner itself
//! (`engine.py`, embedded in the binary).

mod runner;

pub use runner::{MuJoCo, Run, DT, FRICTION, MAX_STEPS, PYTHON_VARIABLE, VENV_PYTHON};
