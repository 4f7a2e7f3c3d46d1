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

impl Mapped {
    /// Hands the pages holding bytes `range` back to the page cache, out of this process's
    /// resident memory (a parser done with them): a later read maps them again from the
    /// file, the same bytes. Only a hint: a failure changes nothing.
    pub fn release(&self, range: std::ops::Range<usize>) {
        let Some(map) = &self.0 else { return };
        if range.is_empty() || range.end > map.len() {
            return;
        }
        // SAFETY: `MADV_DONTNEED` on a read-only, private file mapping that was never
        // written only unmaps its pages: their next access faults them in again from the
        // file, so every byte a `&[u8]` of the mapping shows stays what it was (with the
        // same caveat as mapping at all: another process rewriting the file).
        let advice = memmap2::UncheckedAdvice::DontNeed;
        let _ = unsafe { map.unchecked_advise_range(advice, range.start, range.len()) };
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

#[cfg(test)]
mod tests {
    #[test]
    fn released_pages_read_back_as_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("data");
        let bytes: Vec<u8> = (0..5 * 4096 + 123).map(|i| (i * 7 % 251) as u8).collect();
        std::fs::write(&path, &bytes).unwrap();
        let (file, size) = crate::input::open(&path).unwrap();
        let map = super::map(&file, size).unwrap();
        assert_eq!(&map[..], &bytes[..]);
        map.release(100..3 * 4096 + 5);
        map.release(0..bytes.len());
        map.release(4096..1 << 40); // beyond the end: ignored
        assert_eq!(&map[..], &bytes[..]);
    }
}
