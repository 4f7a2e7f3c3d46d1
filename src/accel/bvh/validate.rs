//! [`Bvh::validate`]: the structural invariants of a hierarchy, checked by the tests after
//! every build they make and by [`super::file`] before a mapped file is used.

use super::wide::{Node, INDEX, LEAF, MAX_DEPTH, QUADRICS, WIDTH};
use super::{Bvh, Leaves, Quadric, NO_PRIM};
use crate::geometry::{Aabb, Geometry, Shape};
use crate::math::Vec3;
use arrayvec::ArrayVec;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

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
    seen: Bits,
    visited: Bits,
}

/// Subtrees walked in parallel once a tree has this many nodes (smaller ones are walked in
/// order, so that the first fault found is always the same one).
const PARALLEL_NODES: usize = 4096;

impl Bvh {
    /// Checks the hierarchy built over `geometry`: every primitive is reachable exactly
    /// once (an instance as one primitive), in a leaf whose box in its parent holds it,
    /// and a triangle leaf holds the shape's own corners; every child node's boxes lie
    /// inside the parent's box for it; nodes use their first lanes, leave the others empty
    /// and order the used ones per octant as a permutation; triangle leaves hold 1–4
    /// triangles, padding after (NaN, no primitive); no path is deeper than the traversal
    /// stack allows. Instances' own hierarchies are checked too, each once. A large tree's
    /// subtrees are walked in parallel.
    pub fn validate(&self, geometry: &Geometry) -> Result<(), String> {
        self.check(geometry, true)
    }

    /// [`Bvh::validate`] but for the triangle leaves' corners, which are not read: what
    /// makes a hierarchy from a file safe to trace (every reference in bounds, every
    /// primitive in one leaf, finite boxes, a tree no deeper than the stack), in a time
    /// that grows with the tree, not with scattered reads of the mesh.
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
        if self.nodes.is_empty() {
            return if total == 0 { Ok(()) } else { Err("primitives but no nodes".into()) };
        }
        self.check_instanced(geometry, corners)?;
        let check = Check {
            geometry,
            corners,
            first,
            seen: Bits::new(total)?,
            visited: Bits::new(self.nodes.len())?,
        };
        // Breadth first from the root until there are enough subtrees to share out.
        let mut frontier = vec![(0usize, 1usize)];
        let wide = self.nodes.len() >= PARALLEL_NODES;
        while wide && !frontier.is_empty() && frontier.len() < 64 * rayon::current_num_threads() {
            let mut next = Vec::new();
            for (n, depth) in frontier {
                self.check_node(&check, n, depth, &mut next)?;
            }
            frontier = next;
        }
        frontier.into_par_iter().try_for_each(|root| {
            let mut stack = vec![root];
            while let Some((n, depth)) = stack.pop() {
                self.check_node(&check, n, depth, &mut stack)?;
            }
            Ok::<(), String>(())
        })?;
        if let Some(i) = check.seen.first_clear(total) {
            let g = check.first.partition_point(|&f| f <= i) - 1;
            return Err(format!("primitive {} of shape {g} is in no leaf", i - check.first[g]));
        }
        Ok(())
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
    fn check_node(
        &self,
        check: &Check,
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
        let node = &self.nodes[n];
        self.check_lanes(n, node)?;
        for lane in 0..node.lanes() {
            let (r, b) = (node.child[lane], node.bounds(lane));
            if r & LEAF == 0 {
                let child =
                    self.nodes.get(r as usize).ok_or_else(|| format!("node {n} points past the nodes"))?;
                for l in 0..child.lanes() {
                    if !inside(&child.bounds(l), &b) {
                        return Err(format!("node {r} lane {l} sticks out of its box in node {n}"));
                    }
                }
                below.push((r as usize, depth + 1));
            } else if r & QUADRICS != 0 {
                self.check_quadric((r & INDEX) as usize, &b, check)?;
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
        let area = |b: &Aabb| super::build::area(b) as f64;
        let root = (0..self.nodes[0].lanes()).fold(Aabb::EMPTY, |a, l| a.union(self.nodes[0].bounds(l)));
        let (mut cost, mut stack) = (1.0, vec![0usize]);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            for lane in 0..node.lanes() {
                let r = node.child[lane];
                let triangles = match (&self.leaves, r & LEAF != 0 && r & QUADRICS == 0) {
                    (_, false) => 1,
                    (Leaves::Corners(l), true) => {
                        l[(r & INDEX) as usize].prim.iter().filter(|&&p| p != NO_PRIM).count()
                    }
                    (Leaves::Compact(l), true) => {
                        l[(r & INDEX) as usize].iter().filter(|&&p| p != NO_PRIM).count()
                    }
                };
                cost += area(&node.bounds(lane)) * triangles as f64 / area(&root);
                if r & LEAF == 0 {
                    stack.push(r as usize);
                }
            }
        }
        cost
    }

    fn check_lanes(&self, n: usize, node: &Node) -> Result<(), String> {
        let used = node.lanes();
        if used == 0 || (used..WIDTH).any(|l| node.bounds(l) != Aabb::EMPTY) {
            return Err(format!("node {n} uses {used} lanes, or an unused lane has a box"));
        }
        if node.planes.iter().any(|axis| axis[..used].iter().any(|v| !v.is_finite())) {
            return Err(format!("node {n} has a box that is not finite"));
        }
        for (octant, &order) in node.order.iter().enumerate() {
            let lanes = (0..WIDTH).map(|j| (order >> (3 * j) & 7) as usize);
            let all = lanes.clone().fold(0u32, |m, l| m | 1 << l) == (1 << WIDTH) - 1;
            if !all || lanes.take(used).any(|l| l >= used) {
                return Err(format!(
                    "node {n}: the order for octant {octant} is no permutation, used lanes first"
                ));
            }
        }
        Ok(())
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
        Self::see(check, *g, *p)?;
        let bounds = match (quadric, &check.geometry.shapes[*g as usize]) {
            (Quadric::Listed(k), shape)
                if std::mem::discriminant(shape) == std::mem::discriminant(&self.shapes[*k]) =>
            {
                self.shapes[*k].bounds(*p as usize)
            }
            (Quadric::Instance(child, transform), Shape::Instance(_)) => {
                // (Its own hierarchy was checked first, `check_instanced`.)
                let root =
                    child.nodes.first().ok_or_else(|| format!("quadric {q}'s instance has no nodes"))?;
                let object = (0..root.lanes()).fold(Aabb::EMPTY, |a, l| a.union(root.bounds(l)));
                object.transformed(&transform.world_from_object)
            }
            _ => return Err(format!("quadric {q} is not what shape {g} holds")),
        };
        if inside(&bounds, b) {
            Ok(())
        } else {
            Err(format!("primitive {p} of shape {g} sticks out of its leaf's box"))
        }
    }

    fn check_leaf(&self, r: u32, b: &Aabb, check: &Check) -> Result<(), String> {
        let k = (r & INDEX) as usize;
        let past = || format!("leaf {r:#x} points past the leaves");
        // Each lane's ids and corners as the leaf holds them.
        let lanes: ArrayVec<((u32, u32), [Vec3; 3]), 4> = match &self.leaves {
            Leaves::Corners(leaves) => {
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
            Leaves::Compact(leaves) => {
                let ids = leaves.get(k).ok_or_else(past)?;
                let count = ids.iter().take_while(|&&i| i != NO_PRIM).count();
                if count == 0 || ids[count..].iter().any(|&i| i != NO_PRIM) {
                    return Err(format!("leaf {r:#x} holds no primitive or has a gap"));
                }
                let triangles = self.spans.last().map_or(0, |s| s.start + s.triangles.len() as u32);
                if let Some(&id) = ids[..count].iter().find(|&&id| id >= triangles) {
                    return Err(format!("leaf {r:#x} names triangle {id}, which does not exist"));
                }
                ids[..count]
                    .iter()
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
