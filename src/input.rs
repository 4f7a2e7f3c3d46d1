//! Opening input files: regular files only, read whole into memory with a bounded,
//! fallibly allocated buffer, with short, plain error messages.
//!
//! Anything that is not a regular file — a FIFO (which would block forever on open), a
//! device such as `/dev/zero` or `/dev/urandom` (which never ends), a directory — is
//! refused from its metadata before it is opened. The file is then opened non-blocking
//! and checked again (it may have been swapped in between), and read up to the size its
//! metadata gave.

use std::io::Read;
use std::path::Path;

/// The largest input file read: 4 GiB (a gzipped mesh may also decompress to at most this,
/// see `scene::MAX_MESH_BYTES`).
pub const MAX_INPUT_BYTES: u64 = 4 << 30;

/// A short reason for an I/O error, without Rust's "(os error 2)" suffix.
pub fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.to_string(),
    }
}

/// Why `metadata` is not that of a regular file, if it is not.
fn not_regular(metadata: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = metadata.file_type();
    let why = if t.is_file() {
        return None;
    } else if t.is_dir() {
        "is a directory, expected a file"
    } else if t.is_fifo() {
        "is a FIFO, expected a regular file"
    } else if t.is_char_device() || t.is_block_device() {
        "is a device, expected a regular file"
    } else if t.is_socket() {
        "is a socket, expected a regular file"
    } else {
        "is not a regular file"
    };
    Some(why)
}

/// Fails unless `path` is an existing regular file (following symlinks); the message
/// says why. Nothing is opened.
pub fn check_file(path: &Path) -> Result<(), String> {
    let metadata = std::fs::metadata(path).map_err(|e| format!("cannot open: {}", io_reason(&e)))?;
    match not_regular(&metadata) {
        Some(why) => Err(why.to_string()),
        None if metadata.len() > MAX_INPUT_BYTES => {
            Err(format!("is {} bytes, more than the {MAX_INPUT_BYTES} accepted", metadata.len()))
        }
        None => Ok(()),
    }
}

/// Opens a regular file (see the module docs) for reading, with [`check_file`]'s messages
/// but no size limit (for readers that never hold the file whole); returns it and its size.
pub fn open(path: &Path) -> Result<(std::fs::File, u64), String> {
    use std::os::unix::fs::OpenOptionsExt;
    let metadata = std::fs::metadata(path).map_err(|e| format!("cannot open: {}", io_reason(&e)))?;
    if let Some(why) = not_regular(&metadata) {
        return Err(why.to_string());
    }
    let cannot_read = |e: std::io::Error| format!("cannot read: {}", io_reason(&e));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
        .map_err(cannot_read)?;
    let metadata = file.metadata().map_err(cannot_read)?;
    if let Some(why) = not_regular(&metadata) {
        return Err(why.to_string());
    }
    Ok((file, metadata.len()))
}

/// Reads a whole regular file (see the module docs), with [`check_file`]'s messages.
pub fn read(path: &Path) -> Result<Vec<u8>, String> {
    check_file(path)?;
    let (file, size) = open(path)?;
    read_from(file, size.min(MAX_INPUT_BYTES))
}

/// The first `size` bytes of `file` (fewer if it is shorter), in a buffer allocated
/// fallibly once the memory budget has room for it.
pub fn read_from(file: std::fs::File, size: u64) -> Result<Vec<u8>, String> {
    crate::memory::check_budget(size, "reading the file")?;
    let mut bytes = crate::memory::try_with_capacity(size as usize, "reading the file")?;
    file.take(size).read_to_end(&mut bytes).map_err(|e| format!("cannot read: {}", io_reason(&e)))?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        assert_eq!(read(Path::new("/dev/zero")).unwrap_err(), "is a device, expected a regular file");
        assert_eq!(read(Path::new("/dev/urandom")).unwrap_err(), "is a device, expected a regular file");
        assert_eq!(read(Path::new("/")).unwrap_err(), "is a directory, expected a file");
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(status.success());
        // Refused before opening: opening a FIFO for reading blocks until a writer comes.
        assert_eq!(read(&fifo).unwrap_err(), "is a FIFO, expected a regular file");
        let file = dir.path().join("f.txt");
        std::fs::write(&file, "hello").unwrap();
        assert_eq!(read(&file).unwrap(), b"hello");
        assert_eq!(read(&dir.path().join("none")).unwrap_err(), "cannot open: no such file");
    }
}
