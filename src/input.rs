//! Files read as untrusted input: a URDF, a mesh, a scenario, a log, a shard's
//! records. Each is refused before it is read when it is not a regular file (a
//! FIFO would block, `/dev/zero` never ends) or when its size is over the cap,
//! and it is read through a reader that stops one byte past the size the file
//! claimed, so a `/proc` file (size 0, endless content) or a file that grows
//! while read is refused instead of filling memory.

use std::fs::{File, Metadata};
use std::io::{self, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// The largest parameter, calibration or baseline file read
/// \[bytes\]: the catalog's baseline is 52 KiB.
pub const MAX_TEXT_BYTES: u64 = 4 << 20;

/// The bytes of the regular file at `path` (symlinks followed), at most `cap`.
pub fn read_capped(path: &Path, cap: u64) -> io::Result<Vec<u8>> {
    // Checked before opening: opening a FIFO blocks until a writer comes.
    regular_size(&std::fs::metadata(path)?, cap)?;
    // O_NONBLOCK: should it have become a FIFO since, the open still returns.
    let file = File::options()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    let size = regular_size(&file.metadata()?, cap)?;
    let mut bytes = Vec::with_capacity(size as usize);
    if let Err(e) = file.take(size + 1).read_to_end(&mut bytes) {
        // /proc/self/pagemap: size 0, and a read of one byte is EINVAL.
        return Err(match size {
            0 => refused(format!(
                "cannot be read ({e}) and its size is 0: expected a regular file (a /proc file?)"
            )),
            _ => e,
        });
    }
    if bytes.len() as u64 != size {
        return Err(refused(format!(
            "read {}{} bytes from a file whose size is {size}: expected a regular file that does not change while read (a /proc file?)",
            bytes.len(),
            if bytes.len() as u64 > size { "+" } else { "" }
        )));
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
pub fn read_text_capped(path: &Path, cap: u64) -> io::Result<String> {
    String::from_utf8(read_capped(path, cap)?)
        .map_err(|e| refused(format!("expected UTF-8 text: {e}")))
}

fn regular_size(meta: &Metadata, cap: u64) -> io::Result<u64> {
    if !meta.is_file() {
        return Err(refused(format!(
            "is {}: expected a regular file",
            kind(meta)
        )));
    }
    if meta.len() > cap {
        return Err(refused(format!(
            "is {} bytes: expected at most {cap}",
            meta.len()
        )));
    }
    Ok(meta.len())
}

/// What kind of file `meta` describes, as an error names it.
fn kind(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

fn refused(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_files_are_refused_before_they_are_read() {
        for (path, says) in [
            ("/dev/zero", "a character device"),
            ("/proc/self/status", "whose size is 0"),
            (
                "/proc/self/pagemap",
                "its size is 0: expected a regular file",
            ),
            ("/", "a directory"),
        ] {
            let e = read_capped(Path::new(path), 1 << 20).unwrap_err();
            assert!(e.to_string().contains(says), "{path}: {e}");
        }
    }

    #[test]
    fn a_file_over_the_cap_is_refused_and_one_under_it_is_read_whole() {
        let path = std::env::temp_dir().join(format!("monodrive-input-{}", std::process::id()));
        std::fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_capped(&path, 10).unwrap(), b"0123456789");
        let e = read_capped(&path, 9).unwrap_err();
        assert!(
            e.to_string().contains("is 10 bytes: expected at most 9"),
            "{e}"
        );
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let path = std::env::temp_dir().join(format!("monodrive-fifo-{}", std::process::id()));
        let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = read_capped(&path, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("a FIFO"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }
}
