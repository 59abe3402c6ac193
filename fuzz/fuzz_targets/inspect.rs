//! `inspect --check`: any bytes give a report, within bounded memory and time.
#![no_main]

use libfuzzer_sys::fuzz_target;
use monodrive::recording::inspect::check_bytes;

fuzz_target!(|data: &[u8]| {
    let _ = check_bytes(data);
});
