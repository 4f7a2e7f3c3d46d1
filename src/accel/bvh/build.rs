//! Binned SAH construction (Wald 2007): at each node the primitive centroids are binned
//! along each axis into [`BINS`] bins, and the split with the lowest surface-area cost
//! `C = C_trav + (A_L·N_L + A_R·N_R)/A` is taken when it beats the leaf cost `N`. The two
//! halves of a large node are built in parallel (rayon::join) into disjoint parts of one
//! preallocated node array; a final pass lays the tree out depth-first with siblings
//! adjacent.

use super::Node;
use crate::geometry::Aabb;
use crate::math::Vec3;

/// Bins per axis.
const BINS: usize = 16;
/// Cost of one traversal step relative to one primitive test.
const TRAVERSAL_COST: f32 = 1.0;
/// Leaves never hold more primitives than this.
pub const MAX_LEAF: usize = 8;
/// Nodes with fewer primitives than this are built on the current thread.
const PARALLEL_MIN: usize = 4096;
/// Below this depth, nodes are split in half instead of by SAH, so the tree is never
/// deeper than `MAX_SAH_DEPTH + 32` ([`super::STACK`] holds that).
pub const MAX_SAH_DEPTH: usize = 64;

/// A node while building: explicit child indices into the build array.
#[derive(Clone, Copy, Debug)]
struct BuildNode {
    bounds: Aabb,
    /// Children in the build array (interior nodes).
    children: [u32; 2],
    /// First primitive and count (leaves; count 0 for interior nodes).
    first: u32,
    count: u32,
}

impl BuildNode {
    const EMPTY: BuildNode = BuildNode { bounds: Aabb::EMPTY, children: [0, 0], first: 0, count: 0 };
}

fn area(b: &Aabb) -> f32 {
    let d = (b.max - b.min).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Per-primitive input: bounds and centroid.
pub struct Input<'a> {
    pub bounds: &'a [Aabb],
    pub centroids: &'a [Vec3],
}

/// Builds the tree over all primitives; returns the final nodes and the primitive order
/// (leaf `first..first+count` indexes into it).
pub fn build(input: &Input) -> (Vec<Node>, Vec<u32>) {
    let n = input.bounds.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    if n == 0 {
        return (vec![Node::leaf(Aabb::EMPTY, 0, 0)], order);
    }
    // A subtree over k primitives uses at most 2k − 1 nodes.
    let mut nodes = vec![BuildNode::EMPTY; 2 * n - 1];
    subtree(input, &mut order, 0, &mut nodes, 0, 0);
    (flatten(&nodes), order)
}

/// Builds the subtree over `order` (whose first element is primitive position `offset`)
/// into `nodes[0]` and the following slots; `base` is `nodes[0]`'s index in the whole
/// build array.
fn subtree(input: &Input, order: &mut [u32], offset: u32, nodes: &mut [BuildNode], base: u32, depth: usize) {
    let bounds = order.iter().fold(Aabb::EMPTY, |b, &i| b.union(input.bounds[i as usize]));
    let leaf = BuildNode { bounds, children: [0, 0], first: offset, count: order.len() as u32 };
    let mid = if depth < MAX_SAH_DEPTH {
        split(input, order, &bounds)
    } else {
        (order.len() > 1).then_some(order.len() / 2)
    };
    let Some(mid) = mid else {
        nodes[0] = leaf;
        return;
    };
    let (left, right) = order.split_at_mut(mid);
    let left_slots = 2 * left.len() - 1;
    let (head, rest) = nodes.split_at_mut(1);
    let (left_nodes, right_nodes) = rest.split_at_mut(left_slots);
    let left_base = base + 1;
    let right_base = left_base + left_slots as u32;
    head[0] = BuildNode { bounds, children: [left_base, right_base], first: 0, count: 0 };
    let right_offset = offset + mid as u32;
    if left.len() + right.len() >= PARALLEL_MIN {
        rayon::join(
            || subtree(input, left, offset, left_nodes, left_base, depth + 1),
            || subtree(input, right, right_offset, right_nodes, right_base, depth + 1),
        );
    } else {
        subtree(input, left, offset, left_nodes, left_base, depth + 1);
        subtree(input, right, right_offset, right_nodes, right_base, depth + 1);
    }
}

/// Chooses a split by binned SAH and partitions `order` around it; `None` makes a leaf.
fn split(input: &Input, order: &mut [u32], bounds: &Aabb) -> Option<usize> {
    let n = order.len();
    if n <= 1 {
        return None;
    }
    let centre_bounds = order.iter().fold(Aabb::EMPTY, |b, &i| b.grow(input.centroids[i as usize]));
    let extent = centre_bounds.max - centre_bounds.min;
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |i: u32| -> usize {
            let c = input.centroids[i as usize][axis];
            (((c - centre_bounds.min[axis]) * scale) as usize).min(BINS - 1)
        };
        let mut counts = [0usize; BINS];
        let mut boxes = [Aabb::EMPTY; BINS];
        for &i in order.iter() {
            let b = bin_of(i);
            counts[b] += 1;
            boxes[b] = boxes[b].union(input.bounds[i as usize]);
        }
        // Sweep from the right to get the area and count right of each boundary.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(boxes[b]);
            cnt += counts[b];
            right_area[b] = area(&acc);
            right_count[b] = cnt;
        }
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for b in 1..BINS {
            acc = acc.union(boxes[b - 1]);
            cnt += counts[b - 1];
            if cnt == 0 || right_count[b] == 0 {
                continue;
            }
            let cost = area(&acc) * cnt as f32 + right_area[b] * right_count[b] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let parent_area = area(bounds).max(f32::MIN_POSITIVE);
    let mid = match best {
        Some((cost, axis, boundary)) => {
            let sah = TRAVERSAL_COST + cost / parent_area;
            if sah >= n as f32 && n <= MAX_LEAF {
                return None;
            }
            let scale = BINS as f32 / extent[axis];
            let left_of = |i: &u32| {
                let c = input.centroids[*i as usize][axis];
                ((((c - centre_bounds.min[axis]) * scale) as usize).min(BINS - 1)) < boundary
            };
            partition(order, left_of)
        }
        // All centroids coincide: split the list in half once it is too long for a leaf.
        None if n <= MAX_LEAF => return None,
        None => n / 2,
    };
    Some(mid)
}

/// Moves the elements satisfying `left` to the front; returns how many there are.
fn partition(order: &mut [u32], left: impl Fn(&u32) -> bool) -> usize {
    let mut i = 0;
    for j in 0..order.len() {
        if left(&order[j]) {
            order.swap(i, j);
            i += 1;
        }
    }
    i
}

/// Lays the build tree out depth-first with the two children of a node adjacent.
fn flatten(build: &[BuildNode]) -> Vec<Node> {
    let mut out = Vec::with_capacity(build.len());
    out.push(Node::leaf(Aabb::EMPTY, 0, 0));
    // (build index, output index) pairs still to emit.
    let mut stack = vec![(0u32, 0u32)];
    while let Some((b, o)) = stack.pop() {
        let node = &build[b as usize];
        if node.count > 0 {
            out[o as usize] = Node::leaf(node.bounds, node.first, node.count);
        } else {
            let left = out.len() as u32;
            out.push(Node::leaf(Aabb::EMPTY, 0, 0));
            out.push(Node::leaf(Aabb::EMPTY, 0, 0));
            out[o as usize] = Node::interior(node.bounds, left);
            stack.push((node.children[1], left + 1));
            stack.push((node.children[0], left));
        }
    }
    out
}
