//! A hint that memory is about to be read (x86's `prefetcht0`), for reads whose addresses
//! are known well before their data is needed: both builds make leaves in the order of a
//! list of triangle ids (Morton order, the SAH tree's order), which reads the mesh's
//! triangles and corners at scattered places (the fast build waited on memory for most of
//! its leaf-making time; with the hint, a sixth less build time on one thread:
//! BENCHMARKS.md, "Huge meshes").
#![allow(unsafe_code)]

use std::ops::Range;

/// Before the leaf of list positions `range` is made: asks, through `hint(id, corners)`,
/// for the vertex indices of the triangle [`INDICES_AHEAD`] positions on (`corners:
/// false`) and for the corners of the one [`CORNERS_AHEAD`] on (whose indices are cached by
/// then); `id(i)` is position `i`'s id, `None` past the list's end.
pub fn ahead(range: Range<usize>, id: impl Fn(usize) -> Option<u32>, hint: impl Fn(u32, bool)) {
    for i in range {
        if let Some(k) = id(i + INDICES_AHEAD) {
            hint(k, false);
        }
        if let Some(k) = id(i + CORNERS_AHEAD) {
            hint(k, true);
        }
    }
}

/// How far ahead [`ahead`] asks for indices and corners (measured on the merged dragons:
/// nearer leaves the memory's latency exposed, farther evicts what is still to be read).
const INDICES_AHEAD: usize = 64;
pub const CORNERS_AHEAD: usize = 24;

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
