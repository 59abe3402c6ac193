//! The scenario parser with its checks: any text gives jobs or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use monodrive::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Scenario::parse(text, "<fuzz>");
    }
});
