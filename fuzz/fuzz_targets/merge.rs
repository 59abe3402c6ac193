//! `merge`: any bytes as a shard's `shard.cbor` are refused or merged, never
//! a panic, an out-of-bounds index or an allocation beyond the input's size.
//! Each input is tried as the file and as the body of a file sealed around it
//! (magic and checksum put right), so the decoder behind the checksum is
//! fuzzed too, not only the checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use monodrive::validate::shard::{merge, ShardResult};
use std::path::{Path, PathBuf};

fn try_merge(bytes: &[u8]) {
    if let Ok(shard) = ShardResult::decode(bytes, Path::new("fuzz")) {
        let _ = merge(&[(PathBuf::from("fuzz"), shard)]);
    }
}

fuzz_target!(|data: &[u8]| {
    try_merge(data);
    let mut sealed = b"MDSHARD\x02".to_vec();
    sealed.extend_from_slice(data);
    let crc = crc32fast::hash(&sealed);
    sealed.extend_from_slice(&crc.to_le_bytes());
    try_merge(&sealed);
});
