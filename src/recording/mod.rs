//! MCAP logs of a job, written with the `foxglove` SDK (one [`Context`] per
//! file, so parallel jobs never cross-talk; chunked, zstd-compressed, with
//! summary, statistics and message indexes) and read back by [`inspect`].
//!
//! Topics (timestamps: simulated time from [`EPOCH_NS`], so a run logs the same
//! messages every time):
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/robot_description` | `RobotDescription` | the URDF text, once |
//! | `/multibody/tf` | `foxglove.FrameTransforms` | world → root link, parent → child for every URDF link |
//! | `/multibody/scene` | `foxglove.SceneUpdate` | the links' URDF visuals, locked to their frames (once) |
//! | `/reduced/tf` | `foxglove.FrameTransforms` | world → `reduced/<run>` per reduced run, and → `mujoco` for the second engine's |
//! | `/scene` | `foxglove.SceneUpdate` | ghosts of the reduced runs and of MuJoCo's |
//! | `/paths` | `foxglove.SceneUpdate` | the ground, and every run's path with a marker where it ends (once) |
//! | `/multibody/state`, `/reduced/<run>/state`, `/mujoco/state` | `State` | every field of [`State`] (MuJoCo's: no energies, slip or work) |
//! | `/compare/<run>/error` | `Errors` | the run's errors against the multibody per sample |
//! | `/log` | `foxglove.Log` | start, parameters, divergences, verdicts |
//!
//! Metadata records `scenario`, `parameters`, `verdicts`; attachments: the URDF and the scenario file.

mod channels;
pub mod framing;
pub mod inspect;
pub mod links;
pub mod live;
pub mod scene;
mod topics;
mod write;

pub use topics::{error_topic, ghost_frame, state_topic, Errors, RobotDescription, EPOCH_NS};
pub use write::{log_writer, write_job, write_passive, write_recording, write_sim, Recording};
