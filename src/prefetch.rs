//! A hint that memory is about to be read (x86's `prefetcht0`), for reads whose addresses
//! are known well before their data is needed: the BVH builds' scattered triangle reads
//! ([`crate::accel`]) and the environment's texels for the rays that escaped
//! ([`crate::render`]).
#![allow(unsafe_code)]

/// Asks for the cache line holding `item` (a no-op off x86-64).
#[inline]
pub fn prefetch<T>(item: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `prefetcht0` is SSE, part of every x86-64 CPU (so the target feature holds);
    // it only hints the cache, never faults and changes nothing the program can observe,
    // and the address is a live reference's.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>(item as *const T as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = item;
}
