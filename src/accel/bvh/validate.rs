//! [`Bvh::validate`]: the structural invariants of a hierarchy, checked by the tests after
//! every build they make and by [`super::file`] before a mapped file is used.

use super::emit::WideNode;
use super::quantized::{self, QNode};
use super::wide::{Node, INDEX, LEAF, MAX_DEPTH, QUADRICS, WIDTH};
use super::{Bvh, Quadric, Tree, NO_PRIM};
use crate::geometry::{Aabb, Geometry, Shape};
use crate::math::Vec3;
use arrayvec::ArrayVec;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// What the checks read of a node of either form.
trait Checked: WideNode {
    /// What is wrong with the node's lanes, if anything: a node uses its first lanes (at
    /// least one), leaves the others empty and has finite boxes.
    fn check_lanes(&self) -> Result<(), String>;
    /// A lane of this node that does not lie inside `b`, its box in the parent.
    fn outside(&self, b: &Aabb) -> Option<usize>;
    /// The leaf entries that leaf reference `r` (of this form) names: leaf indices of the
    /// wide form (none for a quadric), order positions of the lean one.
    fn entries(r: u32) -> std::ops::Range<usize>;
}

impl Checked for Node {
    /// Also: its order per octant is a permutation, the used lanes first.
    fn check_lanes(&self) -> Result<(), String> {
        let used = self.lanes();
        if used == 0 || (used..WIDTH).any(|l| self.bounds(l) != Aabb::EMPTY) {
            return Err(format!("uses {used} lanes, or an unused lane has a box"));
        }
        if self.planes.iter().any(|axis| axis[..used].iter().any(|v| !v.is_finite())) {
            return Err("has a box that is not finite".to_string());
        }
        for (octant, &order) in self.order.iter().enumerate() {
            let lanes = (0..WIDTH).map(|j| (order >> (3 * j) & 7) as usize);
            let all = lanes.clone().fold(0u32, |m, l| m | 1 << l) == (1 << WIDTH) - 1;
            if !all || lanes.take(used).any(|l| l >= used) {
                return Err(format!(
                    "has an order for octant {octant} that is no permutation, used lanes first"
                ));
            }
        }
        Ok(())
    }

    fn outside(&self, b: &Aabb) -> Option<usize> {
        (0..self.lanes()).find(|&l| !inside(&self.bounds(l), b))
    }

    fn entries(r: u32) -> std::ops::Range<usize> {
        let k = (r & INDEX) as usize;
        if r & QUADRICS != 0 {
            k..k
        } else {
            k..k + 1
        }
    }
}

impl Checked for QNode {
    /// Also: its scale exponents are normal ones.
    fn check_lanes(&self) -> Result<(), String> {
        let used = self.lanes();
        if !(1..=WIDTH).contains(&used) || self.child[used..].iter().any(|&c| c != 0) {
            return Err(format!("uses {used} lanes, or an unused lane has a child"));
        }
        if self.origin.iter().any(|o| !o.is_finite()) || self.exponent.contains(&i8::MIN) {
            return Err("has a lattice that is not finite".to_string());
        }
        Ok(())
    }

    /// Its lattice origin, the lower corner of its true boxes' union (quantized boxes
    /// reach past the true ones, so a child's need not lie inside its parent's).
    fn outside(&self, b: &Aabb) -> Option<usize> {
        let origin = Vec3::from_array(self.origin);
        (!inside(&Aabb::new(origin, origin), b)).then_some(0)
    }

    fn entries(r: u32) -> std::ops::Range<usize> {
        let (first, count) = quantized::range_of(r);
        first..first + count
    }
}

/// The SAH cost of the tree of `nodes` whose leaf `r` holds `triangles(r)` primitives.
#[cfg(test)]
fn cost<N: WideNode>(nodes: &[N], triangles: impl Fn(u32) -> usize) -> f64 {
    let area = |b: &Aabb| super::build::area(b) as f64;
    let root = (0..nodes[0].lanes()).fold(Aabb::EMPTY, |a, l| a.union(nodes[0].bounds(l)));
    let (mut cost, mut stack) = (1.0, vec![0usize]);
    while let Some(n) = stack.pop() {
        let node = &nodes[n];
        for lane in 0..node.lanes() {
            let r = node.child(lane);
            let count = if r & LEAF != 0 { triangles(r) } else { 1 };
            cost += area(&node.bounds(lane)) * count as f64 / area(&root);
            if r & LEAF == 0 {
                stack.push(r as usize);
            }
        }
    }
    cost
}

/// Whether `inner` lies inside `outer` (closed boxes).
fn inside(inner: &Aabb, outer: &Aabb) -> bool {
    inner.min.cmpge(outer.min).all() && inner.max.cmple(outer.max).all()
}

/// One bit per item, set at most once by any thread.
struct Bits(Vec<AtomicU64>);

impl Bits {
    fn new(n: usize) -> Result<Bits, String> {
        let mut words = crate::memory::try_with_capacity(n.div_ceil(64), "checking the BVH")?;
        words.extend((0..n.div_ceil(64)).map(|_| AtomicU64::new(0)));
        Ok(Bits(words))
    }

    /// Sets bit `i`; whether it was set before.
    fn set(&self, i: usize) -> bool {
        let bit = 1u64 << (i % 64);
        self.0[i / 64].fetch_or(bit, Ordering::Relaxed) & bit != 0
    }

    fn first_clear(&self, n: usize) -> Option<usize> {
        (0..n).find(|&i| self.0[i / 64].load(Ordering::Relaxed) & 1 << (i % 64) == 0)
    }
}

/// What a check shares between the subtrees it walks in parallel.
struct Check<'a> {
    geometry: &'a Geometry,
    /// Also each triangle leaf's corners against the mesh's (scattered reads of the whole
    /// mesh): the tests' check of a build, not needed to use a file safely.
    corners: bool,
    /// Per shape, the index of its first primitive in `seen`.
    first: Vec<usize>,
    /// `seen` counts the lean form's order positions rather than primitives: the
    /// structure's check (without corners), which then needs no scattered bit per
    /// primitive. Each position in one leaf and every id in range is what tracing needs;
    /// that the order is a permutation, the file's checksum vouches for.
    positions: bool,
    seen: Bits,
    visited: Bits,
}

/// Subtrees walked in parallel once a tree has this many nodes (smaller ones are walked in
/// order, so that the first fault found is always the same one).
const PARALLEL_NODES: usize = 4096;

impl Bvh {
    /// Checks the hierarchy built over `geometry`: every primitive is reachable exactly
    /// once (an instance as one primitive), in a leaf whose box in its parent holds it,
    /// and a triangle leaf holds the shape's own corners; every child node lies inside the
    /// parent's box for it (a wide node's boxes, a quantized node's lattice origin); nodes
    /// use their first lanes, leave the others empty and (wide) order the used ones per
    /// octant as a permutation; triangle leaves hold 1–4 triangles, padding after (NaN, no
    /// primitive), and a lean leaf of a quadric that one alone; no path is deeper than the
    /// traversal stack allows. Instances' own hierarchies are checked too, each once. A
    /// large tree's subtrees are walked in parallel.
    pub fn validate(&self, geometry: &Geometry) -> Result<(), String> {
        self.check(geometry, true)
    }

    /// [`Bvh::validate`] but for the triangle leaves' corners, which are not read: what
    /// makes a hierarchy from a file safe to trace (every reference in bounds, every
    /// primitive in one leaf, finite boxes, a tree no deeper than the stack), in a time
    /// that grows with the tree, not with scattered reads of the mesh. Of the lean form it
    /// checks each order position in one leaf and each id in range (in tree order, no
    /// scattered bit per primitive); its order being a permutation is left to the file's
    /// checksum.
    pub fn validate_structure(&self, geometry: &Geometry) -> Result<(), String> {
        self.check(geometry, false)
    }

    fn check(&self, geometry: &Geometry, corners: bool) -> Result<(), String> {
        let expected = |s: &Shape| if let Shape::Instance(_) = s { 1 } else { s.len() };
        let mut first = Vec::with_capacity(geometry.shapes.len() + 1);
        let mut total = 0;
        for s in &geometry.shapes {
            first.push(total);
            total += expected(s);
        }
        first.push(total);
        if self.tree.node_count() == 0 {
            return if total == 0 { Ok(()) } else { Err("primitives but no nodes".into()) };
        }
        self.check_instanced(geometry, corners)?;
        let positions = match &self.tree {
            Tree::Lean { order, .. } if !corners => {
                if order.len() != total {
                    return Err(format!("its order holds {} primitives, the scene {total}", order.len()));
                }
                true
            }
            _ => false,
        };
        let check = Check {
            geometry,
            corners,
            first,
            positions,
            seen: Bits::new(total)?,
            visited: Bits::new(self.tree.node_count())?,
        };
        match &self.tree {
            Tree::Wide { nodes, .. } => self.walk(&check, nodes)?,
            Tree::Lean { nodes, .. } => self.walk(&check, nodes)?,
        }
        if let Some(i) = check.seen.first_clear(total) {
            if check.positions {
                return Err(format!("order position {i} is in no leaf"));
            }
            let g = check.first.partition_point(|&f| f <= i) - 1;
            return Err(format!("primitive {} of shape {g} is in no leaf", i - check.first[g]));
        }
        Ok(())
    }

    /// Checks every node of `nodes` from the root: breadth first until there are enough
    /// subtrees to share out, then those in parallel. A subtree's nodes and leaf entries
    /// lie in one range of each array (the emitter's layout): once checked, a mapped
    /// file's pages under them go back to the page cache, so the check does not hold the
    /// whole file in the process's memory (the render maps in again what it reads).
    fn walk<N: Checked>(&self, check: &Check, nodes: &[N]) -> Result<(), String> {
        let mut frontier = vec![(0usize, 1usize)];
        let wide = nodes.len() >= PARALLEL_NODES;
        while wide && !frontier.is_empty() && frontier.len() < 64 * rayon::current_num_threads() {
            let mut next = Vec::new();
            for (n, depth) in frontier {
                self.check_node(check, nodes, n, depth, &mut next)?;
            }
            frontier = next;
        }
        frontier.into_par_iter().try_for_each(|root| {
            let mut stack = vec![root];
            // The lowest and the highest-plus-one node and leaf entry seen.
            let (mut seen, mut entries) = ((root.0, root.0), (usize::MAX, 0));
            while let Some((n, depth)) = stack.pop() {
                self.check_node(check, nodes, n, depth, &mut stack)?;
                seen = (seen.0.min(n), seen.1.max(n + 1));
                let node = &nodes[n];
                for r in (0..node.lanes()).map(|l| node.child(l)).filter(|r| r & LEAF != 0) {
                    let e = N::entries(r);
                    entries = (entries.0.min(e.start), entries.1.max(e.end));
                }
            }
            self.tree.release(seen.0..seen.1, entries.0..entries.1);
            Ok::<(), String>(())
        })
    }

    /// Checks each instanced mesh's own hierarchy, once.
    fn check_instanced(&self, geometry: &Geometry, corners: bool) -> Result<(), String> {
        let mut done: Vec<*const Bvh> = Vec::new();
        for (g, _, q) in &self.quadrics {
            if let (Quadric::Instance(child, _), Some(Shape::Instance(i))) =
                (q, geometry.shapes.get(*g as usize))
            {
                if !done.contains(&Arc::as_ptr(child)) {
                    done.push(Arc::as_ptr(child));
                    child.check(&Geometry { shapes: vec![Shape::Mesh((*i.mesh).clone())] }, corners)?;
                }
            }
        }
        Ok(())
    }

    /// Checks node `n` (at `depth`) and its leaves, and pushes its child nodes to `below`.
    fn check_node<N: Checked>(
        &self,
        check: &Check,
        nodes: &[N],
        n: usize,
        depth: usize,
        below: &mut Vec<(usize, usize)>,
    ) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!("node {n} is at depth {depth}, deeper than the stack bound"));
        }
        if check.visited.set(n) {
            return Err(format!("node {n} is reached twice"));
        }
        let node = &nodes[n];
        node.check_lanes().map_err(|e| format!("node {n} {e}"))?;
        for lane in 0..node.lanes() {
            let (r, b) = (node.child(lane), node.bounds(lane));
            if r & LEAF == 0 {
                let child = nodes.get(r as usize).ok_or_else(|| format!("node {n} points past the nodes"))?;
                if let Some(l) = child.outside(&b) {
                    return Err(format!("node {r} lane {l} sticks out of its box in node {n}"));
                }
                below.push((r as usize, depth + 1));
            } else {
                self.check_leaf(r, &b, check)?;
            }
        }
        Ok(())
    }

    /// The tree's cost by the surface area heuristic, relative to its root's box: the
    /// summed surface areas of its nodes plus, per triangle leaf, its area times its
    /// triangles, each over the root's (`Σ A(node)/A(root) + Σ A(leaf)·N(leaf)/A(root)`,
    /// a traversal step and a triangle test costing alike).
    #[cfg(test)]
    pub fn sah_cost(&self) -> f64 {
        match &self.tree {
            Tree::Wide { nodes, leaves } => cost(nodes, |r| match r & QUADRICS {
                0 => leaves[(r & INDEX) as usize].prim.iter().filter(|&&p| p != NO_PRIM).count(),
                _ => 1,
            }),
            Tree::Lean { nodes, .. } => cost(nodes, |r| quantized::range_of(r).1),
        }
    }

    /// Marks primitive `(g, p)` as seen, once.
    fn see(check: &Check, g: u32, p: u32) -> Result<(), String> {
        let (g, p) = (g as usize, p as usize);
        let slot = (g + 1 < check.first.len() && p < check.first[g + 1] - check.first[g])
            .then(|| check.first[g] + p);
        let slot =
            slot.ok_or_else(|| format!("a leaf names primitive {p} of shape {g}, which does not exist"))?;
        if check.seen.set(slot) {
            return Err(format!("primitive {p} of shape {g} is in two leaves"));
        }
        Ok(())
    }

    fn check_quadric(&self, q: usize, b: &Aabb, check: &Check) -> Result<(), String> {
        let (g, p, quadric) = self.quadrics.get(q).ok_or_else(|| format!("quadric {q} does not exist"))?;
        if !check.positions {
            Self::see(check, *g, *p)?;
        }
        let bounds = match (quadric, &check.geometry.shapes[*g as usize]) {
            (Quadric::Listed(k), shape)
                if std::mem::discriminant(shape) == std::mem::discriminant(&self.shapes[*k]) =>
            {
                self.shapes[*k].bounds(*p as usize)
            }
            // (Its own hierarchy was checked first, `check_instanced`.)
            (Quadric::Instance(..), Shape::Instance(i)) => i.bounds(),
            _ => return Err(format!("quadric {q} is not what shape {g} holds")),
        };
        if inside(&bounds, b) {
            Ok(())
        } else {
            Err(format!("primitive {p} of shape {g} sticks out of its leaf's box"))
        }
    }

    /// Checks leaf reference `r` with box `b`: a quadric or a leaf of triangles.
    fn check_leaf(&self, r: u32, b: &Aabb, check: &Check) -> Result<(), String> {
        let k = (r & INDEX) as usize;
        let past = || format!("leaf {r:#x} points past the leaves");
        // Each lane's ids and corners as the leaf holds them.
        let lanes: ArrayVec<((u32, u32), [Vec3; 3]), 4> = match &self.tree {
            Tree::Wide { .. } if r & QUADRICS != 0 => return self.check_quadric(k, b, check),
            Tree::Wide { leaves, .. } => {
                let leaf = leaves.get(k).ok_or_else(past)?;
                let count = leaf.prim.iter().take_while(|&&i| i != NO_PRIM).count();
                if count == 0 || leaf.prim[count..].iter().any(|&i| i != NO_PRIM) {
                    return Err(format!("leaf {r:#x} holds no primitive or has a gap"));
                }
                if leaf.corners.iter().flatten().any(|v| (count..4).any(|l| !v[l].is_nan())) {
                    return Err(format!("leaf {r:#x} has padding lanes that could hit"));
                }
                let corner = |c: usize, l: usize| Vec3::from_array([0, 1, 2].map(|k| leaf.corners[c][k][l]));
                (0..count).map(|l| ((leaf.geom[l], leaf.prim[l]), [0, 1, 2].map(|c| corner(c, l)))).collect()
            }
            Tree::Lean { order, .. } => {
                let (first, count) = quantized::range_of(r);
                let ids = order.get(first..first + count).ok_or_else(past)?;
                if check.positions {
                    if let Some(i) = (first..first + count).find(|&i| check.seen.set(i)) {
                        return Err(format!("order position {i} is in two leaves"));
                    }
                }
                let quadrics = self.quadrics.len() as u32;
                if let Some(&id) = ids.iter().find(|&&id| id >= self.triangles.saturating_add(quadrics)) {
                    return Err(format!("leaf {r:#x} names primitive {id}, which does not exist"));
                }
                if ids[0] >= self.triangles && count == 1 {
                    return self.check_quadric((ids[0] - self.triangles) as usize, b, check);
                }
                if ids.iter().any(|&id| id >= self.triangles) {
                    return Err(format!("leaf {r:#x} holds a quadric among other primitives"));
                }
                if check.positions {
                    // Ids in range name triangles of meshes (the spans are the meshes').
                    return Ok(());
                }
                ids.iter()
                    .map(|&id| match check.corners {
                        true => {
                            let (c, name) = self.triangle(id);
                            (name, c)
                        }
                        false => (self.name_of(id), [Vec3::ZERO; 3]),
                    })
                    .collect()
            }
        };
        for (l, ((g, p), corners)) in lanes.into_iter().enumerate() {
            Self::see(check, g, p)?;
            let Shape::Mesh(m) = &check.geometry.shapes[g as usize] else {
                return Err(format!("leaf {r:#x} holds a triangle of shape {g}, which is no mesh"));
            };
            if !check.corners {
                continue;
            }
            if m.corners(p as usize) != corners {
                return Err(format!("leaf {r:#x} lane {l} is not triangle {p} of shape {g}"));
            }
            if !inside(&corners.iter().fold(Aabb::EMPTY, |a, &c| a.grow(c)), b) {
                return Err(format!("primitive {p} of shape {g} sticks out of its leaf's box"));
            }
        }
        Ok(())
    }
}
