//! Read-only memory maps of input files, so a large mesh file is parsed where the page
//! cache holds it (no copy, no fresh pages to fault in): the one module besides `embree`
//! with `unsafe` code.

#![allow(unsafe_code)]

/// A file mapped read-only (or, when empty, no bytes).
pub struct Mapped(Option<memmap2::Mmap>);

impl std::ops::Deref for Mapped {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        self.0.as_deref().unwrap_or_default()
    }
}

/// Maps the first `size` bytes of `file` (its length when it was opened): a regular file
/// opened for reading (`input::open`).
pub fn map(file: &std::fs::File, size: u64) -> Result<Mapped, String> {
    if size == 0 {
        return Ok(Mapped(None));
    }
    let len = usize::try_from(size).map_err(|_| "too large to map".to_string())?;
    // SAFETY: the mapping is read-only and ray2 never writes its inputs. Another process
    // rewriting the file while it is mapped would change bytes under the parser (which reads
    // them as plain bytes, with every value checked), and truncating it would end the process
    // with SIGBUS: the documented caveat of mapped input, taken for loading at the page
    // cache's speed.
    let map = unsafe { memmap2::MmapOptions::new().len(len).map(file) };
    map.map(|m| Mapped(Some(m))).map_err(|e| format!("cannot map: {}", crate::input::io_reason(&e)))
}
