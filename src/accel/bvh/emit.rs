//! Writing the 8-wide nodes and the leaves of a tree that a builder describes top down
//! ([`Source`]: a part's children, which parts are leaves), in two parallel passes: a
//! plan counts every subtree's nodes and triangle leaves, then the arrays are allocated
//! once at exactly that size and filled, large subtrees in parallel, each into its own
//! part of them. The nodes are zeroed memory (pages are touched once, when written); the
//! leaves take over a buffer the builder is done with where it has one (the SAH build's
//! references: pages already faulted in, 0.11 M fewer faults for the 16 dragons), zeroed
//! memory beyond. Nothing is copied, and each leaf is written once, in place. The plan
//! records each small subtree's children as it finds them (4 bytes a part, as the builder
//! packs it: about 1.5 bytes a triangle), so the fill asks the builder for them only at
//! the few parallel levels.
//!
//! Layout: a planned (large) node first, then its own triangle leaves, then each interior
//! child's subtree in lane order; below that, depth first. Node references are indices
//! into the node array; a triangle leaf's is `LEAF | k`, a quadric's `LEAF | QUADRICS | q`,
//! or, where leaves are ranges of the primitive order (the lean form), any leaf's is its
//! range ([`quantized::range_reference`]; no leaf array is written).

use super::quantized::{self, QNode};
use super::wide::{Node, LEAF, QUADRICS, WIDTH};
use crate::geometry::Aabb;
use crate::memory::{recycle, try_push, try_zeroed};
use arrayvec::ArrayVec;
use bytemuck::Zeroable;
use rayon::prelude::*;

/// A node of either form, as the emitter writes it and the checks read it.
pub trait WideNode: bytemuck::Pod + Send + Sync {
    /// Writes the node of `lanes` children with references `refs` and boxes `boxes`
    /// (overwriting all of it); returns the union of the boxes.
    fn write(&mut self, lanes: usize, refs: &[u32; WIDTH], boxes: &[Aabb; WIDTH]) -> Aabb;
    /// The used lanes (they come first).
    fn lanes(&self) -> usize;
    /// Child `lane`'s box, as the traversal sees it.
    fn bounds(&self, lane: usize) -> Aabb;
    fn child(&self, lane: usize) -> u32;
}

impl WideNode for Node {
    /// Ordered per octant.
    fn write(&mut self, lanes: usize, refs: &[u32; WIDTH], boxes: &[Aabb; WIDTH]) -> Aabb {
        *self = Node::EMPTY;
        for lane in 0..lanes {
            self.set(lane, &boxes[lane], refs[lane]);
        }
        self.sort_octants();
        boxes.iter().fold(Aabb::EMPTY, |a, &b| a.union(b))
    }

    fn lanes(&self) -> usize {
        Node::lanes(self)
    }

    fn bounds(&self, lane: usize) -> Aabb {
        Node::bounds(self, lane)
    }

    fn child(&self, lane: usize) -> u32 {
        self.child[lane]
    }
}

impl WideNode for QNode {
    fn write(&mut self, lanes: usize, refs: &[u32; WIDTH], boxes: &[Aabb; WIDTH]) -> Aabb {
        QNode::write(self, lanes, refs, boxes)
    }

    fn lanes(&self) -> usize {
        self.lanes as usize
    }

    fn bounds(&self, lane: usize) -> Aabb {
        QNode::bounds(self, lane)
    }

    fn child(&self, lane: usize) -> u32 {
        self.child[lane]
    }
}

/// A tree as a builder describes it.
pub trait Source: Sync {
    /// A subtree not yet written: a range of sorted primitives, a binary node.
    type Part: Copy + Send + Sync;
    /// A leaf of triangles, as stored.
    type Leaf: Send + Sync + bytemuck::Pod;
    type Node: WideNode;
    /// Whether leaves are ranges of the primitive order, [`Source::range`].
    const RANGES: bool;
    /// Leaf `part`'s positions in the primitive order: first, count.
    fn range(&self, part: Self::Part) -> (u32, u32);
    /// Whether `part` is one leaf.
    fn is_leaf(&self, part: Self::Part) -> bool;
    /// The children of `part` (a leaf's: itself alone, which happens only at the root).
    fn kids(&self, part: Self::Part) -> ArrayVec<Self::Part, WIDTH>;
    /// For leaf `part` holding one quadric: its index and bounds (`None`: triangles).
    fn quadric(&self, part: Self::Part) -> Option<(u32, Aabb)>;
    /// Writes triangle leaf `part` into `leaf`; returns its bounds.
    fn leaf(&self, part: Self::Part, leaf: &mut Self::Leaf) -> Aabb;
    /// Whether `part`'s children are worth building in parallel.
    fn parallel(&self, part: Self::Part) -> bool;
    /// A part not built in parallel, as the plan records it.
    fn record(&self, part: Self::Part) -> u32;
    /// Where `part`'s children begin, as [`Source::restore`] reads it for the first child.
    fn start(&self, part: Self::Part) -> u32;
    /// The part recorded as `record`, whose previous sibling was recorded as `previous`
    /// (the first child: its parent's [`Source::start`]).
    fn restore(&self, previous: u32, record: u32) -> Self::Part;
}

/// The nodes (root first) and triangle leaves of the tree from `root`; the leaves are
/// written into the memory of `spare` (a buffer the builder no longer needs, see
/// [`recycle`]). Fails only when memory cannot be had.
pub fn emit<S: Source, T: bytemuck::Pod>(
    source: &S,
    root: S::Part,
    spare: Vec<T>,
) -> Result<Emitted<S>, String> {
    let emitter = Emitter { source };
    let plan = emitter.plan(root)?;
    let mut nodes = try_zeroed(plan.nodes as usize, "the BVH's nodes")?;
    // Leaves of no size (ranges) take no memory, however many.
    let mut leaves = match std::mem::size_of::<S::Leaf>() {
        0 => std::iter::repeat_n(S::Leaf::zeroed(), plan.leaves as usize).collect(),
        _ => recycle(spare, plan.leaves as usize, "the BVH's leaves")?,
    };
    emitter.fill(root, plan, Out { nodes: &mut nodes, leaves: &mut leaves, base: (0, 0) });
    Ok((nodes, leaves))
}

/// The nodes and leaves written.
pub type Emitted<S> = (Vec<<S as Source>::Node>, Vec<<S as Source>::Leaf>);

/// How many nodes and triangle leaves a subtree has, and what lies below its root.
struct Plan {
    nodes: u32,
    leaves: u32,
    below: Below,
}

enum Below {
    /// A part built in parallel: the plan of each interior child (lane order).
    Parallel(Vec<Plan>),
    /// A subtree built depth first: each node's children, node after node in the order
    /// [`Emitter::depth_first`] writes them.
    Recorded(Recorded),
}

/// Nodes' children, node after node: `counts[i]` children of node `i`, in `parts` (as
/// [`Source::record`] packs them).
struct Recorded {
    counts: Vec<u8>,
    parts: Vec<u32>,
}

/// The part of the node and leaf arrays a subtree fills; `base` is where both start in the
/// whole arrays.
struct Out<'a, N, L> {
    nodes: &'a mut [N],
    leaves: &'a mut [L],
    base: (u32, u32),
}

struct Emitter<'a, S> {
    source: &'a S,
}

impl<S: Source> Emitter<'_, S> {
    fn is_triangle_leaf(&self, part: S::Part) -> bool {
        self.source.is_leaf(part) && self.source.quadric(part).is_none()
    }

    /// The plan of the subtree from `part` (counted in parallel where large).
    fn plan(&self, part: S::Part) -> Result<Plan, String> {
        if !self.source.parallel(part) {
            let mut recorded = Recorded { counts: Vec::new(), parts: Vec::new() };
            let (nodes, leaves) = self.record(part, &mut recorded)?;
            // The growth's slack (up to half of each) would stay until the fill: ~1 byte a
            // triangle of the build's peak.
            recorded.counts.shrink_to_fit();
            recorded.parts.shrink_to_fit();
            return Ok(Plan { nodes, leaves, below: Below::Recorded(recorded) });
        }
        let kids = self.source.kids(part);
        let direct = kids.iter().filter(|&&k| self.is_triangle_leaf(k)).count() as u32;
        let interior: Vec<_> = kids.iter().copied().filter(|&k| !self.source.is_leaf(k)).collect();
        let kids = interior.into_par_iter().map(|k| self.plan(k)).collect::<Result<Vec<_>, _>>()?;
        let nodes = 1 + kids.iter().map(|p| p.nodes).sum::<u32>();
        let leaves = direct + kids.iter().map(|p| p.leaves).sum::<u32>();
        Ok(Plan { nodes, leaves, below: Below::Parallel(kids) })
    }

    /// Appends the children of every node of the subtree from `part` to `recorded`, depth
    /// first; returns the subtree's node and triangle leaf counts.
    fn record(&self, part: S::Part, recorded: &mut Recorded) -> Result<(u32, u32), String> {
        let kids = self.source.kids(part);
        // Grown as pushes grow (amortized), fallibly.
        let room = try_push(&mut recorded.counts, kids.len() as u8)
            && kids.iter().all(|&k| try_push(&mut recorded.parts, self.source.record(k)));
        if !room {
            return Err("out of memory: the BVH's plan".to_string());
        }
        let (mut nodes, mut leaves) = (1, 0);
        for &k in &kids {
            if !self.source.is_leaf(k) {
                let (n, l) = self.record(k, recorded)?;
                (nodes, leaves) = (nodes + n, leaves + l);
            } else if self.source.quadric(k).is_none() {
                leaves += 1;
            }
        }
        Ok((nodes, leaves))
    }

    /// Writes the subtree from `part`, planned by `plan`, into `out` (exactly its size);
    /// returns its bounds.
    fn fill(&self, part: S::Part, plan: Plan, out: Out<S::Node, S::Leaf>) -> Aabb {
        let planned = match plan.below {
            Below::Recorded(recorded) => {
                let mut reader = Reader { recorded: &recorded, at: (0, 0) };
                return self.depth_first(part, &mut reader, out.nodes, out.leaves, &mut (0, 0), out.base);
            }
            Below::Parallel(planned) => planned,
        };
        let kids = self.source.kids(part);
        let (node, mut nodes) = out.nodes.split_first_mut().expect("a subtree has a node");
        let (mut node_at, mut leaf_at) = (out.base.0 + 1, out.base.1);
        let mut refs = [0u32; WIDTH];
        let mut boxes = [Aabb::EMPTY; WIDTH];
        let mut leaves = out.leaves;
        for (lane, &k) in kids.iter().enumerate() {
            if self.source.is_leaf(k) {
                (refs[lane], boxes[lane]) = self.leaf(k, &mut leaves, &mut leaf_at);
            }
        }
        let mut parts = Vec::with_capacity(planned.len());
        let mut planned = planned.into_iter();
        for (lane, &k) in kids.iter().enumerate() {
            if !self.source.is_leaf(k) {
                let p = planned.next().expect("a plan per interior child");
                let (n, rest) = std::mem::take(&mut nodes).split_at_mut(p.nodes as usize);
                let (l, rest_leaves) = std::mem::take(&mut leaves).split_at_mut(p.leaves as usize);
                (nodes, leaves) = (rest, rest_leaves);
                refs[lane] = node_at;
                let base = (node_at, leaf_at);
                (node_at, leaf_at) = (node_at + p.nodes, leaf_at + p.leaves);
                parts.push((lane, k, p, Out { nodes: n, leaves: l, base }));
            }
        }
        let built: Vec<(usize, Aabb)> =
            parts.into_par_iter().map(|(lane, k, p, out)| (lane, self.fill(k, p, out))).collect();
        for (lane, b) in built {
            boxes[lane] = b;
        }
        node.write(kids.len(), &refs, &boxes)
    }

    /// Writes the next recorded subtree, from `part`, depth first: its node at
    /// `nodes[at.0]`, its leaves from `leaves[at.1]` on, advancing `at`; `base` is where
    /// `nodes` and `leaves` start in the whole arrays. Returns its bounds.
    fn depth_first(
        &self,
        part: S::Part,
        reader: &mut Reader,
        nodes: &mut [S::Node],
        leaves: &mut [S::Leaf],
        at: &mut (usize, usize),
        base: (u32, u32),
    ) -> Aabb {
        let kids = reader.next(self.source, part);
        let here = at.0;
        at.0 += 1;
        let mut refs = [0u32; WIDTH];
        let mut boxes = [Aabb::EMPTY; WIDTH];
        for (lane, &k) in kids.iter().enumerate() {
            if self.source.is_leaf(k) {
                let mut leaf_at = base.1 + at.1 as u32;
                (refs[lane], boxes[lane]) = self.leaf(k, &mut &mut leaves[at.1..], &mut leaf_at);
                at.1 = (leaf_at - base.1) as usize;
            } else {
                refs[lane] = base.0 + at.0 as u32;
                boxes[lane] = self.depth_first(k, reader, nodes, leaves, at, base);
            }
        }
        nodes[here].write(kids.len(), &refs, &boxes)
    }

    /// Leaf `part`: its reference and bounds. A triangle leaf is written to the front of
    /// `leaves` (which then starts after it) as leaf number `*at` (then advanced).
    fn leaf(&self, part: S::Part, leaves: &mut &mut [S::Leaf], at: &mut u32) -> (u32, Aabb) {
        let range = || {
            let (first, count) = self.source.range(part);
            quantized::range_reference(first, count)
        };
        if let Some((q, bounds)) = self.source.quadric(part) {
            return (if S::RANGES { range() } else { LEAF | QUADRICS | q }, bounds);
        }
        let (slot, rest) = std::mem::take(leaves).split_first_mut().expect("a slot per planned leaf");
        let bounds = self.source.leaf(part, slot);
        *leaves = rest;
        *at += 1;
        (if S::RANGES { range() } else { LEAF | (*at - 1) }, bounds)
    }
}

/// Reads [`Recorded`] children node after node.
struct Reader<'a> {
    recorded: &'a Recorded,
    /// The next node's count and its first part.
    at: (usize, usize),
}

impl Reader<'_> {
    /// The next node's children, those of `parent`.
    fn next<S: Source>(&mut self, source: &S, parent: S::Part) -> ArrayVec<S::Part, WIDTH> {
        let (c, p) = self.at;
        let count = self.recorded.counts[c] as usize;
        self.at = (c + 1, p + count);
        let mut previous = source.start(parent);
        let records = &self.recorded.parts[p..p + count];
        records
            .iter()
            .map(|&r| {
                let kid = source.restore(previous, r);
                previous = r;
                kid
            })
            .collect()
    }
}
