//! monodrive's integration tests, one binary: each module is one area
//! (physics, inputs, outputs, logs, the CLI), and every test runs against the
//! library or the built `monodrive` binary. One binary links once and keeps
//! both threads busy to the end, where 23 ran one after another.

mod architecture;
mod baseline;
mod calibrate;
mod cli;
mod control;
mod dynamics;
mod indicators;
mod kinetostatics;
mod live;
mod meshes;
mod mujoco;
mod multibody_energy;
mod outputs;
mod params;
mod passive;
mod planning;
mod recording;
mod reduced_coordinates;
mod report_html;
mod rimless;
mod rolling;
mod shards;
mod statics;
mod tracking;
mod urdf;
mod validate;
mod variants;
