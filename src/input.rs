//! Opening input files with short, plain error messages.

use std::path::Path;

/// A short reason for an I/O error, without Rust's "(os error 2)" suffix.
pub fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.to_string(),
    }
}

/// Fails unless `path` is an existing regular file; the message says why.
pub fn check_file(path: &Path) -> Result<(), String> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err("is a directory, expected a file".to_string()),
        Ok(_) => Ok(()),
        Err(e) => Err(format!("cannot open: {}", io_reason(&e))),
    }
}

/// Reads a whole file, with [`check_file`]'s messages.
pub fn read(path: &Path) -> Result<Vec<u8>, String> {
    check_file(path)?;
    std::fs::read(path).map_err(|e| format!("cannot read: {}", io_reason(&e)))
}
