//! Read-only memory maps of input files, so a large mesh file is parsed where the page
//! cache holds it (no copy, no fresh pages to fault in): the one module besides `embree`
//! with `unsafe` code.
//!
//! A mapped file that another process truncates faults on the next read past its new end
//! (SIGBUS), in whatever parser or thread reads it. Every mapping is registered with its
//! error line while it lives; a SIGBUS handler that finds the faulting address in one
//! writes that line (`ray2: error: FILE: the file shrank while it was read …`) and ends
//! the process with exit 1 (the input changed under the run: a retry may succeed). A fault
//! anywhere else goes to the handler that was there before (Rust's, or the default
//! action). Mapped input is read while a scene loads, before any output file exists, so
//! there is no temporary output to remove.

#![allow(unsafe_code)]

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::sync::OnceLock;

/// A file's bytes: mapped read-only (registered, see the module docs), read into memory
/// when every registration slot is taken, or none when it is empty.
pub struct Mapped {
    bytes: Bytes,
}

enum Bytes {
    Empty,
    Map(memmap2::Mmap, &'static Slot),
    Read(Vec<u8>),
}

impl std::ops::Deref for Mapped {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match &self.bytes {
            Bytes::Empty => &[],
            Bytes::Map(map, _) => map,
            Bytes::Read(bytes) => bytes,
        }
    }
}

impl Drop for Mapped {
    fn drop(&mut self) {
        if let Bytes::Map(_, slot) = &self.bytes {
            slot.clear();
        }
    }
}

impl Mapped {
    /// Hands the pages holding bytes `range` back to the page cache, out of this process's
    /// resident memory (a parser done with them): a later read maps them again from the
    /// file, the same bytes. Only a hint: a failure changes nothing.
    pub fn release(&self, range: std::ops::Range<usize>) {
        let Bytes::Map(map, _) = &self.bytes else { return };
        if range.is_empty() || range.end > map.len() {
            return;
        }
        // SAFETY: `MADV_DONTNEED` on a read-only, private file mapping that was never
        // written only unmaps its pages: their next access faults them in again from the
        // file, so every byte a `&[u8]` of the mapping shows stays what it was (with the
        // same caveat as mapping at all: another process changing the file).
        let advice = memmap2::UncheckedAdvice::DontNeed;
        let _ = unsafe { map.unchecked_advise_range(advice, range.start, range.len()) };
    }
}

/// Maps the first `size` bytes of `file` (its length when it was opened), the regular
/// file at `path` opened for reading (`input::open`); `path` names it in the error line of
/// a fault (see the module docs).
pub fn map(file: &std::fs::File, size: u64, path: &Path) -> Result<Mapped, String> {
    if size == 0 {
        return Ok(Mapped { bytes: Bytes::Empty });
    }
    let len = usize::try_from(size).map_err(|_| "too large to map".to_string())?;
    let Some(slot) = Slot::claim() else {
        // Read from offset 0 whatever the file's position (it is shared with its clones).
        crate::memory::check_budget(size, "reading the file")?;
        let mut bytes = crate::memory::try_vec(len, 0u8, "reading the file")?;
        let read = std::os::unix::fs::FileExt::read_exact_at(file, &mut bytes, 0);
        read.map_err(|e| format!("cannot read: {}", crate::input::io_reason(&e)))?;
        return Ok(Mapped { bytes: Bytes::Read(bytes) });
    };
    // SAFETY: the mapping is read-only and ray2 never writes its inputs. Another process
    // rewriting the file while it is mapped changes bytes under the parser, which reads
    // them as plain bytes with every value checked; one truncating it makes the next read
    // past the new end fault, which the handler turns into an error line and exit 1 (the
    // mapping is registered below before any byte of it is read).
    let map = unsafe { memmap2::MmapOptions::new().len(len).map(file) };
    let map = match map {
        Ok(map) => map,
        Err(e) => {
            slot.release();
            return Err(format!("cannot map: {}", crate::input::io_reason(&e)));
        }
    };
    let message = format!(
        "ray2: error: {}: the file shrank while it was read (another process truncated it)\n",
        crate::one_line(&path.display().to_string())
    );
    slot.fill(map.as_ptr() as usize, map.len(), message);
    Ok(Mapped { bytes: Bytes::Map(map, slot) })
}

/// A live mapping's address range and its error line, read by the signal handler without
/// locks: `start` is set last and cleared first, so a non-zero `start` means the rest is
/// that mapping's.
struct Slot {
    taken: AtomicBool,
    start: AtomicUsize,
    end: AtomicUsize,
    message: AtomicPtr<u8>,
    message_len: AtomicUsize,
}

/// How many mappings can live at once; past that a file is read into memory instead.
/// Mesh files are mapped one per loading thread at a time.
const SLOTS: usize = 256;

#[allow(clippy::declare_interior_mutable_const)] // a template for the array, never used alone
const FREE: Slot = Slot {
    taken: AtomicBool::new(false),
    start: AtomicUsize::new(0),
    end: AtomicUsize::new(0),
    message: AtomicPtr::new(std::ptr::null_mut()),
    message_len: AtomicUsize::new(0),
};

static SLOTS_IN_USE: [Slot; SLOTS] = [FREE; SLOTS];

impl Slot {
    /// A free slot, taken, with the handler installed; `None` when every slot is taken (or
    /// the handler cannot be installed: the file is then read, not mapped).
    fn claim() -> Option<&'static Slot> {
        install_handler().ok()?;
        let free =
            |s: &&Slot| s.taken.compare_exchange(false, true, Ordering::AcqRel, Ordering::Relaxed).is_ok();
        SLOTS_IN_USE.iter().find(free)
    }

    /// Registers the mapping `start..start + len` with its error line (kept until cleared).
    fn fill(&self, start: usize, len: usize, message: String) {
        let message = Box::leak(message.into_boxed_str());
        self.message.store(message.as_mut_ptr(), Ordering::Relaxed);
        self.message_len.store(message.len(), Ordering::Relaxed);
        self.end.store(start + len, Ordering::Relaxed);
        self.start.store(start, Ordering::Release);
    }

    /// Unregisters the mapping and frees its line and the slot.
    fn clear(&self) {
        self.start.store(0, Ordering::Release);
        let (ptr, len) = (self.message.load(Ordering::Relaxed), self.message_len.load(Ordering::Relaxed));
        self.message.store(std::ptr::null_mut(), Ordering::Relaxed);
        if !ptr.is_null() {
            // SAFETY: `ptr` and `len` are the leaked `Box<str>` of `fill`, taken back once:
            // the slot no longer shows it (start is 0), and the only reader, the handler,
            // reads it only for a fault inside this mapping, which is being dropped and so
            // no longer read.
            drop(unsafe { Box::from_raw(std::ptr::slice_from_raw_parts_mut(ptr, len)) });
        }
        self.release();
    }

    fn release(&self) {
        self.taken.store(false, Ordering::Release);
    }

    /// The error line of the mapping holding `address`, if this slot's does.
    fn line_for(&self, address: usize) -> Option<(*const u8, usize)> {
        let start = self.start.load(Ordering::Acquire);
        let holds = start != 0 && start <= address && address < self.end.load(Ordering::Relaxed);
        holds.then(|| {
            (self.message.load(Ordering::Relaxed).cast_const(), self.message_len.load(Ordering::Relaxed))
        })
    }
}

/// The SIGBUS action before ours, for faults outside every mapping.
static PREVIOUS: OnceLock<nix::sys::signal::SigAction> = OnceLock::new();

/// Installs [`on_sigbus`] once; an error when the kernel refuses it.
fn install_handler() -> Result<(), nix::Error> {
    use nix::sys::signal::{sigaction, SaFlags, SigAction, SigHandler, SigSet, Signal};
    static INSTALLED: OnceLock<Result<(), nix::Error>> = OnceLock::new();
    *INSTALLED.get_or_init(|| {
        let ours = SigAction::new(
            SigHandler::SigAction(on_sigbus),
            SaFlags::SA_SIGINFO | SaFlags::SA_ONSTACK,
            SigSet::empty(),
        );
        // SAFETY: `on_sigbus` is async-signal-safe: it reads atomics, calls write(2) and
        // _exit(2), or hands the signal to the previous action, stored before ours is
        // installed (so it reads an initialised `PREVIOUS`).
        let previous = unsafe { sigaction(Signal::SIGBUS, &ours) }?;
        let _ = PREVIOUS.set(previous);
        Ok(())
    })
}

/// The SIGBUS handler (see the module docs).
extern "C" fn on_sigbus(signal: libc::c_int, info: *mut libc::siginfo_t, context: *mut libc::c_void) {
    use nix::sys::signal::SigHandler;
    // SAFETY: the kernel passes a valid siginfo for an SA_SIGINFO handler; `si_addr` is
    // the faulting address for SIGBUS.
    let address = unsafe { (*info).si_addr() } as usize;
    if let Some((line, len)) = SLOTS_IN_USE.iter().find_map(|s| s.line_for(address)) {
        // SAFETY: `line` and `len` are a registered mapping's error line, alive while the
        // mapping is (the faulting read is of it); write(2) and _exit(2) are
        // async-signal-safe, and _exit ends the process without returning to the fault.
        unsafe {
            libc::write(libc::STDERR_FILENO, line.cast(), len);
            libc::_exit(1);
        }
    }
    match PREVIOUS.get().map(|p| p.handler()) {
        // SAFETY: the previous handler, called as the kernel would have called it.
        Some(SigHandler::SigAction(previous)) => previous(signal, info, context),
        Some(SigHandler::Handler(previous)) => previous(signal),
        // The default action: restored, then the faulting instruction runs again and the
        // kernel ends the process with SIGBUS, as without this handler.
        _ => {
            let default = nix::sys::signal::SigAction::new(
                SigHandler::SigDfl,
                nix::sys::signal::SaFlags::empty(),
                nix::sys::signal::SigSet::empty(),
            );
            // SAFETY: installing the default action is async-signal-safe (sigaction(2)).
            let _ = unsafe { nix::sys::signal::sigaction(nix::sys::signal::Signal::SIGBUS, &default) };
        }
    }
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
        let map = super::map(&file, size, &path).unwrap();
        assert_eq!(&map[..], &bytes[..]);
        map.release(100..3 * 4096 + 5);
        map.release(0..bytes.len());
        map.release(4096..1 << 40); // beyond the end: ignored
        assert_eq!(&map[..], &bytes[..]);
    }

    #[test]
    fn slots_are_taken_back_and_past_the_last_the_file_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("data");
        std::fs::write(&path, b"0123456789").unwrap();
        let (file, size) = crate::input::open(&path).unwrap();
        // More mappings at once than slots: the rest are read, all show the file.
        let many: Vec<_> = (0..super::SLOTS + 3).map(|_| super::map(&file, size, &path).unwrap()).collect();
        assert!(many.iter().all(|m| &m[..] == b"0123456789"));
        assert!(many.iter().any(|m| matches!(m.bytes, super::Bytes::Read(_))));
        drop(many);
        // The slots are free again.
        assert!(matches!(super::map(&file, size, &path).unwrap().bytes, super::Bytes::Map(..)));
    }
}
