//! 4-wide nodes: the binary SAH tree collapsed so that each node holds up to four
//! children, their boxes in structure-of-arrays form for one SIMD slab test of all four
//! (the layout of Embree's BVH4). Collapsing repeatedly opens the child with the largest
//! surface area until a node has four children or only leaves.

use super::build::{area, BuildNode};
use crate::math::Vec4;

/// Children per node.
pub const WIDTH: usize = 4;

/// A child reference: `EMPTY`, an interior node index, or (bit 31) a leaf holding
/// primitives `first .. first + count` encoded as `LEAF | first << 3 | (count − 1)`.
pub const EMPTY: u32 = u32::MAX;
pub const LEAF: u32 = 1 << 31;
/// Leaves hold at most 8 primitives (3 bits) starting below 2^28.
pub const MAX_LEAF_FIRST: u32 = 1 << 28;

/// The leaf reference of primitives `first .. first + count`.
pub fn leaf_ref(first: u32, count: u32) -> u32 {
    debug_assert!((1..=8).contains(&count) && first < MAX_LEAF_FIRST);
    LEAF | first << 3 | (count - 1)
}

/// `(first, count)` of a leaf reference.
pub fn leaf_range(r: u32) -> (usize, usize) {
    (((r & !LEAF) >> 3) as usize, (r & 7) as usize + 1)
}

/// Four child boxes (lanes) and their references.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Node {
    /// Lower corners: x, y and z of the four children.
    pub min: [Vec4; 3],
    /// Upper corners.
    pub max: [Vec4; 3],
    pub child: [u32; WIDTH],
}

const _: () = assert!(std::mem::size_of::<Node>() == 128);

impl Node {
    const EMPTY: Node =
        Node { min: [Vec4::INFINITY; 3], max: [Vec4::NEG_INFINITY; 3], child: [EMPTY; WIDTH] };

    fn set(&mut self, lane: usize, b: &BuildNode, child: u32) {
        for k in 0..3 {
            self.min[k][lane] = b.bounds.min[k];
            self.max[k][lane] = b.bounds.max[k];
        }
        self.child[lane] = child;
    }
}

/// Collapses the binary tree (root at `build[0]`) into 4-wide nodes, root first. Fails
/// only when memory cannot be had.
pub fn collapse(build: &[BuildNode]) -> Result<Vec<Node>, String> {
    // Each wide node stands for at least one interior binary node, and a full binary tree
    // has one interior node fewer than it has leaves.
    let leaves = build.iter().filter(|n| n.count > 0).count();
    let mut out = crate::memory::try_with_capacity(leaves.max(1), "the BVH's nodes")?;
    out.push(Node::EMPTY);
    let root = &build[0];
    if root.count > 0 {
        out[0].set(0, root, leaf_ref(root.first, root.count));
        return Ok(out);
    }
    // (binary interior node, the wide node it becomes)
    let mut stack = vec![(0usize, 0usize)];
    while let Some((b, o)) = stack.pop() {
        let [l, r] = build[b].children;
        let mut kids = [l as usize, r as usize, 0, 0];
        let mut len = 2;
        while len < WIDTH {
            let open = (0..len)
                .filter(|&i| build[kids[i]].count == 0)
                .max_by(|&x, &y| area(&build[kids[x]].bounds).total_cmp(&area(&build[kids[y]].bounds)));
            let Some(i) = open else { break };
            let [l, r] = build[kids[i]].children;
            kids[i] = l as usize;
            kids[len] = r as usize;
            len += 1;
        }
        for (lane, &k) in kids[..len].iter().enumerate() {
            let node = &build[k];
            if node.count > 0 {
                out[o].set(lane, node, leaf_ref(node.first, node.count));
            } else {
                out.push(Node::EMPTY);
                let index = out.len() - 1;
                out[o].set(lane, node, index as u32);
                stack.push((k, index));
            }
        }
    }
    Ok(out)
}
