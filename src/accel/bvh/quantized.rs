//! The lean form's 8-wide node: its children's boxes quantized to 8 bits per plane relative
//! to the node's own box, as in the compressed wide BVH of Ylitie, Karras and Laine (2017),
//! in 96 bytes where a [`super::wide::Node`] takes 256.
//!
//! Per axis `k`, the node stores the origin `oₖ` (the lower corner of the union of its
//! children's boxes) and a power of two `sₖ = 2^eₖ`, the least with `255·sₖ` at least the
//! union's extent; a child's plane is the integer `q` with `oₖ + q·sₖ` below its lower
//! bound (`q` rounded down) or above its upper one (rounded up). The product `q·sₖ` is exact
//! (8 bits times a power of two), so the decoded plane is `oₖ + q·sₖ` rounded once, the same
//! with or without a fused multiply-add; the build checks every decoded plane against the
//! true bound and steps `q` outwards until it holds, so a decoded box always contains the
//! child's true box, and the slab test on it stays conservative ([`super::traverse`]).
//!
//! The node keeps no per-octant order (the traversal sorts the hit children by entry
//! distance), and its child references are those of the wide node: an interior node's
//! index, or a leaf ([`LEAF`]) naming a range of the primitive order.

use super::wide::{LEAF, WIDTH};
use crate::geometry::Aabb;
use crate::math::Vec3;

/// A lean leaf reference: [`LEAF`], the count less one (bits 29–30) and the first position
/// in the primitive order (bits 0–28).
pub const COUNT_SHIFT: u32 = 29;
pub const FIRST: u32 = (1 << COUNT_SHIFT) - 1;

/// The reference to the leaf of order positions `first..first + count` (`count` 1 to 4,
/// `first + count` at most [`super::MAX_PRIMITIVES`]).
pub fn range_reference(first: u32, count: u32) -> u32 {
    debug_assert!((1..=4).contains(&count) && first <= FIRST);
    LEAF | (count - 1) << COUNT_SHIFT | first
}

/// Leaf reference `r`'s order positions (first, count).
pub fn range_of(r: u32) -> (usize, usize) {
    ((r & FIRST) as usize, ((r >> COUNT_SHIFT & 3) + 1) as usize)
}

/// Eight quantized child boxes and their references.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C, align(32))]
pub struct QNode {
    /// The origin `o` of the quantization lattice.
    pub origin: [f32; 3],
    /// Each axis's scale exponent `e` (`s = 2^e`).
    pub exponent: [i8; 3],
    /// The used lanes (they come first).
    pub lanes: u8,
    /// `q[2k]` the lower and `q[2k + 1]` the upper plane on axis `k`, one lane per child.
    pub q: [[u8; WIDTH]; 6],
    pub child: [u32; WIDTH],
}

const _: () = assert!(std::mem::size_of::<QNode>() == 96);

/// The least and greatest scale exponents (`2^e` a normal number, `255·2^e` finite below
/// `e = 120`; above it the decoded upper planes may round to `+∞`, which stays conservative).
const MIN_EXPONENT: i32 = -126;
const MAX_EXPONENT: i32 = 127;

/// `2^e` for `e` within the normal exponents.
#[inline(always)]
pub fn scale(e: i8) -> f32 {
    f32::from_bits(((i32::from(e) + 127) as u32) << 23)
}

/// The plane `o + q·s`: the decoding every reader uses, build and traversal alike.
#[inline(always)]
pub fn decode(origin: f32, s: f32, q: u8) -> f32 {
    f32::from(q) * s + origin
}

impl QNode {
    /// Writes the node of `lanes` children with references `refs` and boxes `boxes`;
    /// returns the union of the boxes.
    pub fn write(&mut self, lanes: usize, refs: &[u32; WIDTH], boxes: &[Aabb; WIDTH]) -> Aabb {
        let union = boxes[..lanes].iter().fold(Aabb::EMPTY, |a, &b| a.union(b));
        *self = QNode {
            origin: [0.0; 3],
            exponent: [0; 3],
            lanes: lanes as u8,
            q: [[0; WIDTH]; 6],
            child: [0; WIDTH],
        };
        self.child[..lanes].copy_from_slice(&refs[..lanes]);
        for k in 0..3 {
            let lower: [f32; WIDTH] = std::array::from_fn(|l| boxes[l].min[k]);
            let upper: [f32; WIDTH] = std::array::from_fn(|l| boxes[l].max[k]);
            let (origin, e, q) = quantize(union.min[k], union.max[k], &lower[..lanes], &upper[..lanes]);
            (self.origin[k], self.exponent[k]) = (origin, e);
            // (Unused lanes: the empty interval `[255, 0]`, which the traversal masks off.)
            for (l, &(a, b)) in q.iter().enumerate() {
                (self.q[2 * k][l], self.q[2 * k + 1][l]) = (a, b);
            }
        }
        union
    }

    /// Child `lane`'s decoded box (which holds its true box).
    pub fn bounds(&self, lane: usize) -> Aabb {
        let plane = |p: usize| {
            let k = p / 2;
            decode(self.origin[k], scale(self.exponent[k]), self.q[p][lane])
        };
        Aabb::new(Vec3::new(plane(0), plane(2), plane(4)), Vec3::new(plane(1), plane(3), plane(5)))
    }
}

/// One axis: the origin, the exponent and each lane's (lower, upper) plane for true bounds
/// `lower`/`upper` within `[min, max]`. The planes are first rounded in `f32` (scaling by
/// `1/s` is exact), then stepped outwards where the decoding falls short.
fn quantize(min: f32, max: f32, lower: &[f32], upper: &[f32]) -> (f32, i8, [(u8, u8); WIDTH]) {
    let origin = if min.is_finite() { min } else { 0.0 };
    let extent = f64::from(max) - f64::from(origin);
    let mut e = if extent > 0.0 && extent.is_finite() {
        ((extent / 255.0).log2().ceil() as i32).clamp(MIN_EXPONENT, MAX_EXPONENT)
    } else {
        MIN_EXPONENT
    };
    loop {
        let s = scale(e as i8);
        let inv = 1.0 / f64::from(s);
        let mut q = [(255u8, 0u8); WIDTH];
        let mut fits = true;
        for (l, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
            let at = |v: f32| (f64::from(v) - f64::from(origin)) * inv;
            let mut a = at(lo).floor().clamp(0.0, 255.0) as u8;
            if a > 0 && decode(origin, s, a) > lo {
                a -= 1;
            }
            let mut b = at(hi).ceil().clamp(0.0, 255.0) as u8;
            if b < 255 && decode(origin, s, b) < hi {
                b += 1;
            }
            fits &= decode(origin, s, a) <= lo && decode(origin, s, b) >= hi;
            q[l] = (a, b);
        }
        if fits || e >= MAX_EXPONENT {
            return (origin, e as i8, q);
        }
        e += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoded_boxes_hold_the_true_boxes() {
        let boxes: [Aabb; WIDTH] = std::array::from_fn(|l| {
            let a = Vec3::new(l as f32 * 0.37 - 1.0, 1e-7 * l as f32, 1000.0 + l as f32 * 1e-3);
            let b = a + Vec3::new(0.1 + l as f32 * 0.01, 3e-8, 1e-4);
            Aabb::new(a, b)
        });
        let refs = std::array::from_fn(|l| l as u32);
        for lanes in [1, 5, WIDTH] {
            let mut node = QNode::zeroed_node();
            let union = node.write(lanes, &refs, &boxes);
            for (l, b) in boxes.iter().enumerate().take(lanes) {
                let d = node.bounds(l);
                assert!(d.min.cmple(b.min).all() && d.max.cmpge(b.max).all(), "{lanes} {l}: {d:?} {b:?}");
                assert!(d.min.cmpge(union.min).all(), "the lattice starts at the union's corner");
            }
        }
    }

    #[test]
    fn extreme_extents_stay_conservative() {
        let boxes = [
            Aabb::new(Vec3::splat(-3e38), Vec3::splat(3e38)),
            Aabb::new(Vec3::ZERO, Vec3::ZERO),
            Aabb::new(Vec3::splat(1e-30), Vec3::splat(2e-30)),
        ];
        let mut all = [Aabb::EMPTY; WIDTH];
        all[..3].copy_from_slice(&boxes);
        let mut node = QNode::zeroed_node();
        node.write(3, &[0; WIDTH], &all);
        for (l, b) in boxes.iter().enumerate() {
            let d = node.bounds(l);
            assert!(d.min.cmple(b.min).all() && d.max.cmpge(b.max).all(), "{l}: {d:?} {b:?}");
        }
    }

    impl QNode {
        fn zeroed_node() -> QNode {
            bytemuck::Zeroable::zeroed()
        }
    }
}
