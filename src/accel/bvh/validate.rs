//! [`Bvh::validate`]: the structural invariants of a built hierarchy, checked by the tests
//! after every build they make.

use super::wide::{Node, INDEX, LEAF, MAX_DEPTH, QUADRICS, WIDTH};
use super::{Bvh, Leaves, Quadric, NO_PRIM};
use crate::geometry::{Aabb, Geometry, Shape};
use crate::math::Vec3;

/// Whether `inner` lies inside `outer` (closed boxes).
fn inside(inner: &Aabb, outer: &Aabb) -> bool {
    inner.min.cmpge(outer.min).all() && inner.max.cmple(outer.max).all()
}

impl Bvh {
    /// Checks the hierarchy built over `geometry`: every primitive is reachable exactly
    /// once (an instance as one primitive), in a leaf whose box in its parent holds it,
    /// and a triangle leaf holds the shape's own corners; every child node's boxes lie
    /// inside the parent's box for it; nodes use their first lanes, leave the others empty
    /// and order the used ones per octant as a permutation; triangle leaves hold 1–4
    /// triangles, padding after (NaN, no primitive); no path is deeper than the traversal
    /// stack allows. Instances' own hierarchies are checked too.
    pub fn validate(&self, geometry: &Geometry) -> Result<(), String> {
        let expected = |s: &Shape| if let Shape::Instance(_) = s { 1 } else { s.len() };
        let mut seen: Vec<Vec<bool>> = geometry.shapes.iter().map(|s| vec![false; expected(s)]).collect();
        if self.nodes.is_empty() {
            return if seen.iter().all(Vec::is_empty) {
                Ok(())
            } else {
                Err("primitives but no nodes".into())
            };
        }
        let mut visited = vec![false; self.nodes.len()];
        let mut stack = vec![(0usize, 1usize)];
        while let Some((n, depth)) = stack.pop() {
            if depth > MAX_DEPTH {
                return Err(format!("node {n} is at depth {depth}, deeper than the stack bound"));
            }
            if std::mem::replace(&mut visited[n], true) {
                return Err(format!("node {n} is reached twice"));
            }
            let node = &self.nodes[n];
            self.check_lanes(n, node)?;
            for lane in 0..node.lanes() {
                let (r, b) = (node.child[lane], node.bounds(lane));
                if r & LEAF == 0 {
                    let child =
                        self.nodes.get(r as usize).ok_or(format!("node {n} points past the nodes"))?;
                    for l in 0..child.lanes() {
                        if !inside(&child.bounds(l), &b) {
                            return Err(format!("node {r} lane {l} sticks out of its box in node {n}"));
                        }
                    }
                    stack.push((r as usize, depth + 1));
                } else if r & QUADRICS != 0 {
                    self.check_quadric((r & INDEX) as usize, &b, geometry, &mut seen)?;
                } else {
                    self.check_leaf(r, &b, geometry, &mut seen)?;
                }
            }
        }
        for (g, seen) in seen.iter().enumerate() {
            if let Some(p) = seen.iter().position(|s| !s) {
                return Err(format!("primitive {p} of shape {g} is in no leaf"));
            }
        }
        Ok(())
    }

    /// The tree's cost by the surface area heuristic, relative to its root's box: the
    /// summed surface areas of its nodes plus, per triangle leaf, its area times its
    /// triangles, each over the root's (`Σ A(node)/A(root) + Σ A(leaf)·N(leaf)/A(root)`,
    /// a traversal step and a triangle test costing alike).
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
        for (octant, &order) in node.order.iter().enumerate() {
            let lanes: Vec<usize> = (0..WIDTH).map(|j| (order >> (3 * j) & 7) as usize).collect();
            let mut sorted = lanes.clone();
            sorted.sort();
            if sorted != (0..WIDTH).collect::<Vec<_>>() || lanes[..used].iter().any(|&l| l >= used) {
                return Err(format!(
                    "node {n}: the order for octant {octant} is no permutation, used lanes first"
                ));
            }
        }
        Ok(())
    }

    /// Marks primitive `(g, p)` as seen, once.
    fn see(seen: &mut [Vec<bool>], g: u32, p: u32) -> Result<(), String> {
        let slot = seen.get_mut(g as usize).and_then(|s| s.get_mut(p as usize));
        let slot = slot.ok_or(format!("a leaf names primitive {p} of shape {g}, which does not exist"))?;
        if std::mem::replace(slot, true) {
            return Err(format!("primitive {p} of shape {g} is in two leaves"));
        }
        Ok(())
    }

    fn check_quadric(
        &self,
        q: usize,
        b: &Aabb,
        geometry: &Geometry,
        seen: &mut [Vec<bool>],
    ) -> Result<(), String> {
        let (g, p, quadric) = self.quadrics.get(q).ok_or(format!("quadric {q} does not exist"))?;
        Self::see(seen, *g, *p)?;
        let bounds = match (quadric, &geometry.shapes[*g as usize]) {
            (Quadric::Listed(k), shape)
                if std::mem::discriminant(shape) == std::mem::discriminant(&self.shapes[*k]) =>
            {
                self.shapes[*k].bounds(*p as usize)
            }
            (Quadric::Instance(child, transform), Shape::Instance(i)) => {
                child.validate(&Geometry { shapes: vec![Shape::Mesh((*i.mesh).clone())] })?;
                let root = &child.nodes[0];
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

    fn check_leaf(
        &self,
        r: u32,
        b: &Aabb,
        geometry: &Geometry,
        seen: &mut [Vec<bool>],
    ) -> Result<(), String> {
        let k = (r & INDEX) as usize;
        let past = || format!("leaf {r:#x} points past the leaves");
        // Each lane's ids and corners as the leaf holds them.
        let lanes: Vec<((u32, u32), [Vec3; 3])> = match &self.leaves {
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
                    .map(|&id| {
                        let (c, name) = self.triangle(id);
                        (name, c)
                    })
                    .collect()
            }
        };
        for (l, ((g, p), corners)) in lanes.into_iter().enumerate() {
            Self::see(seen, g, p)?;
            let Shape::Mesh(m) = &geometry.shapes[g as usize] else {
                return Err(format!("leaf {r:#x} holds a triangle of shape {g}, which is no mesh"));
            };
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
