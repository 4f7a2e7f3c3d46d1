//! The bottom of the fast build: each range of at most [`TREELET`] primitives of one group
//! that the Morton splits reach (a treelet) is ordered by a binned SAH tree of its own
//! ([`super::build`]'s splits, over the treelet's references gathered once), and the
//! treelet's splits are kept as one byte per primitive: `gaps[i]` the depth of the node
//! that splits between primitives `i − 1` and `i` ([`UNSPLIT`] where none does). A node's
//! own gap is the shallowest within its range (every other one belongs to a descendant),
//! so [`split`] finds it again from the range alone, as the Morton split is found from the
//! codes: the nodes are then written as any other ([`super::emit`]).
//!
//! Splitting at the highest differing code bit cuts the Morton curve where its cells jump,
//! and near the leaves a cell holds a handful of triangles in no useful order: on the 16
//! merged dragons the Morton tree's SAH cost was 2.2× the full build's (BENCHMARKS.md).

use super::build::{split_or_halve, Extent, PrimRef};

/// The most primitives a treelet holds (their references, 128 KB, within a core's cache;
/// enough of them that the mesh's reads can be hinted far enough ahead. 4096 against 256:
/// the 55.8 M merged dragons' lean render 8 % quicker, the build 10 % slower;
/// docs/perf-history.md).
pub const TREELET: usize = 1 << 12;

/// A gap no node splits at (within a leaf).
pub const UNSPLIT: u8 = u8::MAX;

/// Levels a treelet's tree may need below its SAH levels: halving [`TREELET`] primitives
/// reaches single ones within 12.
pub const HALVINGS: usize = 12;
const _: () = assert!(TREELET <= 1 << HALVINGS);

/// Orders `refs` (a treelet) by a binned SAH tree, nodes at depths below `sah_levels`
/// split by SAH and deeper ones halved, and writes each split's depth into `gaps`
/// (`gaps[i]` before `refs[i]`; `gaps[0]` is not written). At most `sah_levels + HALVINGS`
/// levels deep, which must stay below [`UNSPLIT`].
pub fn order(refs: &mut [PrimRef], gaps: &mut [u8], sah_levels: usize) {
    assert!(sah_levels + HALVINGS < UNSPLIT as usize && refs.len() == gaps.len());
    gaps.iter_mut().skip(1).for_each(|g| *g = UNSPLIT);
    node(refs, gaps, &Extent::of(refs), 0, sah_levels);
}

fn node(refs: &mut [PrimRef], gaps: &mut [u8], extent: &Extent, depth: usize, sah_levels: usize) {
    let Some((mid, left, right)) = split_or_halve(refs, extent, depth < sah_levels) else {
        return;
    };
    gaps[mid] = depth as u8;
    let (l, r) = refs.split_at_mut(mid);
    let (lg, rg) = gaps.split_at_mut(mid);
    node(l, lg, &left, depth + 1, sah_levels);
    node(r, rg, &right, depth + 1, sah_levels);
}

/// Where a node of a treelet, whose range's gaps are `gaps` (at least two primitives),
/// splits: the index of its shallowest gap.
pub fn split(gaps: &[u8]) -> usize {
    // Two passes that vectorize: the least depth, then where it is.
    let least = gaps[1..].iter().copied().min().expect("a node of two or more");
    1 + gaps[1..].iter().position(|&g| g == least).expect("the least is there")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use crate::math::Vec3;

    #[test]
    fn every_node_is_found_again_from_its_gaps() {
        // 40 unit boxes along x in shuffled order: the tree sorts them, and each node's
        // range splits where the order put its children.
        let xs: Vec<u32> = (0..40).map(|i| (i * 17) % 40).collect();
        let mut refs: Vec<PrimRef> = xs
            .iter()
            .map(|&x| {
                PrimRef::new(
                    &Aabb::new(Vec3::new(x as f32, 0.0, 0.0), Vec3::new(x as f32 + 1.0, 1.0, 1.0)),
                    x,
                    false,
                )
            })
            .collect();
        let mut gaps = vec![0; refs.len()];
        order(&mut refs, &mut gaps, 64);
        let sorted: Vec<u32> = refs.iter().map(PrimRef::index).collect();
        let mut all = sorted.clone();
        all.sort_unstable();
        assert_eq!(all, (0..40).collect::<Vec<_>>(), "the same boxes");
        // Walk the ranges down from the whole: every split leaves each side's boxes apart
        // from the other's (SAH splits along x), and ranges of four or fewer have no gap
        // of their own left.
        let mut stack = Vec::new();
        stack.push(0..refs.len());
        let mut leaves = 0;
        while let Some(r) = stack.pop() {
            if r.len() <= 4 {
                assert!(gaps[r.start + 1..r.end].iter().all(|&g| g == UNSPLIT), "{r:?}");
                leaves += 1;
                continue;
            }
            let mid = r.start + split(&gaps[r.clone()]);
            let (left, right) = (&sorted[r.start..mid], &sorted[mid..r.end]);
            assert!(left.iter().max() < right.iter().min(), "{left:?} | {right:?}");
            stack.push(r.start..mid);
            stack.push(mid..r.end);
        }
        assert!((10..20).contains(&leaves), "40 boxes in leaves of up to four: {leaves}");
    }

    #[test]
    fn deep_trees_halve_below_their_sah_levels() {
        let mut refs: Vec<PrimRef> =
            (0..64).map(|i| PrimRef::new(&Aabb::new(Vec3::ZERO, Vec3::ONE), i, false)).collect();
        let mut gaps = vec![0; refs.len()];
        order(&mut refs, &mut gaps, 0);
        // Coincident boxes, halved: 64 → leaves of four in four levels.
        let depths: Vec<u8> = gaps[1..].iter().copied().filter(|&g| g != UNSPLIT).collect();
        assert_eq!(depths.len(), 15);
        assert_eq!(depths.iter().max(), Some(&3));
    }
}
