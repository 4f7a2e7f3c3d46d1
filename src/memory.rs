//! Fallible allocation for buffers whose size an input controls: an image, a mesh, a ray
//! set. Under a memory limit (`ulimit -v`) such a buffer ends the run with a clean error
//! instead of aborting the process. And the memory budget: what the process may still
//! take, which the loader and the accelerators' layout choice are measured against.

use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// The budget the user set (`--memory`), in bytes; `u64::MAX` when none.
static LIMIT: AtomicU64 = AtomicU64::new(u64::MAX);

/// Caps the process's memory at `bytes` in all (`ray2 render --memory`): [`budget`] never
/// exceeds what is left of it.
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes, Ordering::Relaxed);
}

/// The bytes this process may still take: the least of what the kernel could give without
/// swapping (`MemAvailable`), what an address-space limit (`ulimit -v`) leaves above the
/// current address space, and what [`set_limit`]'s cap leaves above the current resident
/// memory. Read when asked, so it accounts for everything allocated so far.
pub fn budget() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let available = field(&meminfo, "MemAvailable:").unwrap_or(u64::MAX);
    let address_space = match nix::sys::resource::getrlimit(nix::sys::resource::Resource::RLIMIT_AS) {
        Ok((soft, _)) if soft != nix::sys::resource::RLIM_INFINITY => {
            soft.saturating_sub(field(&status, "VmSize:").unwrap_or(0))
        }
        _ => u64::MAX,
    };
    let capped = LIMIT.load(Ordering::Relaxed).saturating_sub(field(&status, "VmRSS:").unwrap_or(0));
    available.min(address_space).min(capped)
}

/// The field `name` (`"VmRSS:"`) of a `/proc` status text, in bytes.
fn field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    Some(line[name.len()..].trim().trim_end_matches("kB").trim().parse::<u64>().ok()? * 1024)
}

/// The bytes this process holds in memory now (its resident set; 0 where it cannot be read).
pub fn resident() -> u64 {
    field(&std::fs::read_to_string("/proc/self/status").unwrap_or_default(), "VmRSS:").unwrap_or(0)
}

/// `bytes` as a short size for messages: "870 MB", "12.4 GB".
pub fn size(bytes: u64) -> String {
    match bytes {
        b if b >= 10 << 30 => format!("{:.0} GB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 30 => format!("{:.1} GB", b as f64 / (1u64 << 30) as f64),
        b => format!("{} MB", b.div_ceil(1 << 20)),
    }
}

/// Fails, naming `what`, when `bytes` more would not fit in the [`budget`]: for buffers
/// whose size an input sets, before they are allocated (an allocation the kernel grants
/// may still not be there when it is filled).
pub fn check_budget(bytes: u64, what: &str) -> Result<(), String> {
    let budget = budget();
    if bytes > budget {
        return Err(format!("out of memory: {what} needs {}, {} available", size(bytes), size(budget)));
    }
    Ok(())
}

/// `len` copies of `value`, or an error naming `what` when the memory cannot be had.
pub fn try_vec<T: Clone>(len: usize, value: T, what: &str) -> Result<Vec<T>, String> {
    let mut v = try_with_capacity(len, what)?;
    v.resize(len, value);
    Ok(v)
}

/// `len` zeros, or an error naming `what`: allocated as zeroed memory (fresh pages the kernel
/// has zeroed already: no pass over them, and pages never written take no memory). Items
/// aligned beyond what `malloc` guarantees (16 bytes) get no such memory (the standard
/// library then clears the block itself, on one thread: 0.3 s for the 16 dragons' 325 MB
/// of wide nodes): they are written as zeros on all threads.
pub fn try_zeroed<T: bytemuck::Zeroable + Clone + Send + Sync>(
    len: usize,
    what: &str,
) -> Result<Vec<T>, String> {
    if std::mem::align_of::<T>() <= 16 {
        return bytemuck::allocation::try_zeroed_vec(len).map_err(|_| out_of_memory::<T>(len, what));
    }
    let mut v = Vec::new();
    extend_zeroed(&mut v, len, what)?;
    Ok(v)
}

/// Appends `more` zeros to `v`, written on all threads, or an error naming `what`.
fn extend_zeroed<T: bytemuck::Zeroable + Clone + Send + Sync>(
    v: &mut Vec<T>,
    more: usize,
    what: &str,
) -> Result<(), String> {
    try_grow(v, more, what)?;
    v.par_extend(rayon::iter::repeat_n(T::zeroed(), more));
    Ok(())
}

/// `len` items of `B` in the memory of `v`, whose contents are lost: the pages `v` has
/// faulted in are used again instead of being returned to the kernel and faulted in anew
/// (a fault costs some microseconds on a virtual machine). The items are whatever `v` held,
/// seen as `B` (the caller overwrites them all), and zeros beyond (appended on all
/// threads). `v` is first cut to a whole number of `B`s, and its allocation shrunk or grown
/// in place where the allocator can (glibc remaps a large block, copying nothing); where
/// the alignments differ, the result is a fresh zeroed vector.
pub fn recycle<A: bytemuck::Pod, B: bytemuck::Pod + Send + Sync>(
    mut v: Vec<A>,
    len: usize,
    what: &str,
) -> Result<Vec<B>, String> {
    let (a, b) = (std::mem::size_of::<A>(), std::mem::size_of::<B>());
    // The fewest `A`s that make a whole number of `B`s.
    let unit = (1..=b).find(|k| k * a % b == 0).unwrap_or(b);
    let keep = v.capacity() / unit * unit;
    if keep == 0 {
        return try_zeroed(len, what);
    }
    v.resize(keep, A::zeroed());
    v.shrink_to(keep);
    let Ok(mut w) = bytemuck::allocation::try_cast_vec::<A, B>(v) else {
        return try_zeroed(len, what);
    };
    if len <= w.len() {
        w.truncate(len);
        w.shrink_to_fit();
        return Ok(w);
    }
    let more = len - w.len();
    extend_zeroed(&mut w, more, what)?;
    Ok(w)
}

/// The message for `len` more items of `T` that could not be had for `what`.
fn out_of_memory<T>(len: usize, what: &str) -> String {
    let bytes = (len as u128).saturating_mul(std::mem::size_of::<T>() as u128);
    format!("out of memory: {what} needs {} MB more", bytes.div_ceil(1 << 20))
}

/// An empty vector with room for `len` items, or an error naming `what`.
pub fn try_with_capacity<T>(len: usize, what: &str) -> Result<Vec<T>, String> {
    let mut v = Vec::new();
    try_grow(&mut v, len, what)?;
    Ok(v)
}

/// Makes room for `more` items in `v`, or an error naming `what`.
pub fn try_grow<T>(v: &mut Vec<T>, more: usize, what: &str) -> Result<(), String> {
    v.try_reserve_exact(more).map_err(|_| out_of_memory::<T>(more, what))
}

/// Appends `x` to `v`, growing it fallibly (amortized, as `push` grows); false when the
/// memory cannot be had. For buffers filled one item at a time from an input.
pub fn try_push<T>(v: &mut Vec<T>, x: T) -> bool {
    let room = v.try_reserve(1).is_ok();
    if room {
        v.push(x);
    }
    room
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_follows_the_cap() {
        assert!(budget() > 0, "this machine has some memory available");
        assert_eq!(size(5 << 20), "5 MB");
        assert_eq!(size(3 << 29), "1.5 GB");
        assert_eq!(size(12 << 30), "12 GB");
        assert!(check_budget(u64::MAX, "the test").unwrap_err().starts_with("out of memory: the test needs"));
    }

    #[test]
    fn recycled_memory_holds_the_length_asked_for() {
        // 32-byte items into 48-byte ones (a whole number at every third), shorter and
        // longer than what the memory held; another alignment gets fresh zeros.
        let v = || (0..10u64).map(|k| [k; 4]).collect::<Vec<[u64; 4]>>();
        let short: Vec<[u64; 6]> = recycle(v(), 2, "x").unwrap();
        assert_eq!(short, vec![[0, 0, 0, 0, 1, 1], [1, 1, 2, 2, 2, 2]]);
        let long: Vec<[u64; 6]> = recycle(v(), 8, "x").unwrap();
        assert_eq!((long.len(), long[5], long[7]), (8, [7, 7, 8, 8, 8, 8], [0; 6]));
        let other: Vec<[u8; 48]> = recycle(v(), 3, "x").unwrap();
        assert_eq!(other, vec![[0; 48]; 3]);
        assert!(recycle::<[u64; 4], [u64; 6]>(v(), usize::MAX / 64, "x")
            .unwrap_err()
            .starts_with("out of memory"));
    }

    #[test]
    fn impossible_sizes_are_errors_not_aborts() {
        let e = try_vec(usize::MAX / 2, 0u64, "the test buffer").unwrap_err();
        assert!(e.starts_with("out of memory: the test buffer needs"), "{e}");
        assert_eq!(try_vec(3, 7u8, "x").unwrap(), vec![7, 7, 7]);
    }
}
