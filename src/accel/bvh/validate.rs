//! [`Bvh::validate`]: the structural invariants of a built hierarchy, checked by the tests
//! after every build they make.

use super::build::MAX_SAH_DEPTH;
use super::wide::{Node, INDEX, LEAF, QUADRICS, WIDTH};
use super::{Bvh, Quadric, NO_PRIM};
use crate::geometry::Aabb;
use crate::math::Vec3;

/// Whether `inner` lies inside `outer` (closed boxes).
fn inside(inner: &Aabb, outer: &Aabb) -> bool {
    inner.min.cmpge(outer.min).all() && inner.max.cmple(outer.max).all()
}

impl Bvh {
    /// Checks that every primitive is reachable exactly once, in a leaf whose box in its
    /// parent holds it; that every child node's boxes lie inside the parent's box for it;
    /// that nodes use their first lanes, leave the others empty and order the used ones
    /// per octant as a permutation; that leaves hold 1–4 triangles (padding after, NaN) or
    /// one quadric flagged as such; and that no path is deeper than the traversal stack
    /// allows. Instances' own hierarchies are checked too.
    pub fn validate(&self) -> Result<(), String> {
        if self.nodes.is_empty() {
            return if self.prims.is_empty() { Ok(()) } else { Err("primitives but no nodes".into()) };
        }
        let mut seen = vec![false; self.prims.len()];
        let mut visited = vec![false; self.nodes.len()];
        let mut stack = vec![(0usize, 1usize)];
        while let Some((n, depth)) = stack.pop() {
            if depth > MAX_SAH_DEPTH + 32 {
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
                } else {
                    self.check_leaf(r, &b, &mut seen)?;
                }
            }
        }
        match seen.iter().position(|s| !s) {
            Some(p) => Err(format!("primitive {p} is in no leaf")),
            None => Ok(()),
        }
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

    fn check_leaf(&self, r: u32, b: &Aabb, seen: &mut [bool]) -> Result<(), String> {
        let leaf =
            self.leaves.get((r & INDEX) as usize).ok_or(format!("leaf {r:#x} points past the leaves"))?;
        let count = leaf.index.iter().take_while(|&&i| i != NO_PRIM).count();
        if count == 0 || leaf.index[count..].iter().any(|&i| i != NO_PRIM) {
            return Err(format!("leaf {r:#x} holds no primitive or has a gap"));
        }
        for (l, &i) in leaf.index[..count].iter().enumerate() {
            let p =
                self.prims.get(i as usize).ok_or(format!("leaf {r:#x} names primitive {i}, past the end"))?;
            if std::mem::replace(&mut seen[i as usize], true) {
                return Err(format!("primitive {i} is in two leaves"));
            }
            if p.is_quadric() != (r & QUADRICS != 0) || p.is_quadric() && count != 1 {
                return Err(format!("leaf {r:#x} mixes a quadric with others, or is flagged wrongly"));
            }
            let bounds = if p.is_quadric() {
                match &self.quadrics[p.quadric()] {
                    Quadric::Listed(k) => self.shapes[*k].bounds(p.prim as usize),
                    Quadric::Instance(child, transform) => {
                        child.validate()?;
                        if child.prims.iter().enumerate().any(|(j, p)| p.prim as usize != j) {
                            return Err("an instanced mesh's BVH does not list its triangles in order".into());
                        }
                        let root = &child.nodes[0];
                        let object = (0..root.lanes()).fold(Aabb::EMPTY, |a, l| a.union(root.bounds(l)));
                        object.transformed(&transform.world_from_object)
                    }
                }
            } else {
                let corner = |c: usize| Vec3::from_array([0, 1, 2].map(|k| leaf.corners[c][k][l]));
                (0..3).fold(Aabb::EMPTY, |a, c| a.grow(corner(c)))
            };
            if !inside(&bounds, b) {
                return Err(format!("primitive {i} sticks out of its leaf's box"));
            }
        }
        if leaf.corners.iter().flatten().any(|v| (count..4).any(|l| !v[l].is_nan())) {
            return Err(format!("leaf {r:#x} has padding lanes that could hit"));
        }
        Ok(())
    }
}
