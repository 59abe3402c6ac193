//! The URDF loader with its Gazebo extension: any text gives a robot or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use monodrive::robot::{load_urdf_str, LoadOptions};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = load_urdf_str(text, "<fuzz>", &LoadOptions::default());
    }
});
