//! The robot both models run: its URDF (generated from parameters, or read
//! from a file), how the URDF is loaded, and the [`Description`] the reduced
//! models read from it.

use super::{generate_urdf, load_urdf_str, Description, LoadOptions, LoadedRobot};
use crate::error::Error;
use std::path::Path;

/// A robot as the harness runs it.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The URDF text.
    pub urdf: String,
    /// What names the URDF in errors: `<generated>` or its file.
    pub file: String,
    /// How the URDF is loaded (a file's meshes are found from its directory).
    pub options: LoadOptions,
    /// What it describes.
    pub description: Description,
    /// Gravity \[m/s²\].
    pub g: f64,
}

impl Robot {
    /// Generates and loads the robot of `params`.
    pub fn new(params: &crate::params::Params) -> Result<Self, Error> {
        let urdf = generate_urdf(params);
        let description = Description::from_urdf(&urdf, "<generated>")?;
        Ok(Self {
            urdf,
            file: "<generated>".into(),
            options: LoadOptions::default(),
            description,
            g: params.g,
        })
    }

    /// Reads and loads the URDF at `path` with `options` (its relative mesh
    /// filenames resolved from its directory), under gravity `g`.
    pub fn from_file(path: &Path, mut options: LoadOptions, g: f64) -> Result<Self, Error> {
        let urdf = super::xml::read_urdf(path, options.allow_large)?;
        let file = path.display().to_string();
        options.urdf_dir = path.parent().map(Path::to_path_buf);
        let description = Description::from_loaded(&load_urdf_str(&urdf, &file, &options)?, &file)?;
        Ok(Self {
            urdf,
            file,
            options,
            description,
            g,
        })
    }

    /// A fresh multibody of the URDF.
    pub fn load(&self) -> Result<LoadedRobot, Error> {
        load_urdf_str(&self.urdf, &self.file, &self.options)
    }
}
