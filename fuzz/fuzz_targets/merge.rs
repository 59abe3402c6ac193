//! `merge`: any bytes as a shard's `shard.cbor` are refused or merged, never
//! a panic, an out-of-bounds index or an allocation beyond the input's size.
#![no_main]

use libfuzzer_sys::fuzz_target;
use monodrive::validate::shard::{merge, ShardResult};
use std::path::{Path, PathBuf};

fuzz_target!(|data: &[u8]| {
    if let Ok(shard) = ShardResult::decode(data, Path::new("fuzz")) {
        let _ = merge(&[(PathBuf::from("fuzz"), shard)]);
    }
});
