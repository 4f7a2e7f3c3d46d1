//! Hints ([`crate::prefetch`]) for the builds' reads: both make leaves in the order of a list of
//! triangle ids (Morton order, the SAH tree's order), which reads the mesh's triangles and
//! corners at scattered places (the fast build waited on memory for most of its
//! leaf-making time; with the hints, a sixth less build time on one thread: BENCHMARKS.md,
//! "Huge meshes").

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
