//! The in-house bounding volume hierarchy over all primitives of a scene.
//!
//! Built by binned SAH as a binary tree ([`build`]) and collapsed into 8-wide nodes
//! ([`wide`], 256 bytes: child boxes in structure-of-arrays form and the children's
//! front-to-back order per ray octant). Leaves hold up to four primitives in one [`Leaf`]:
//! triangles' corners in SoA form, tested four at a time; spheres, cylinders and mesh
//! instances keep their own definition and are flagged in the leaf reference.
//! [`traverse`] walks the tree (AVX2 or SSE2, chosen at run time) and, for shadow rays,
//! stops at the first hit.

mod build;
#[cfg(test)]
mod tests;
mod traverse;
#[cfg(test)]
mod validate;
mod wide;

use super::Accel;
use crate::geometry::{Aabb, Geometry, Mesh, Shape, Transform, Triangles4};
use crate::math::{Vec3, Vec4};
use crate::memory::{try_grow, try_with_capacity};
use crate::ray::{Hit, Ray};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;
use wide::Node;

/// The most primitives one BVH holds (the build's node array, `2n − 1` entries, and leaf
/// indices stay well inside 32 bits).
pub const MAX_PRIMITIVES: usize = 1 << 28;

/// A primitive while building: where it came from, and (bit 31 of `slot`) whether it is
/// a quadric, whose data then sits at `quadrics[slot & !QUADRIC]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prim {
    geom: u32,
    prim: u32,
    slot: u32,
}

const QUADRIC: u32 = 1 << 31;

impl Prim {
    fn is_quadric(&self) -> bool {
        self.slot & QUADRIC != 0
    }

    fn quadric(&self) -> usize {
        (self.slot & !QUADRIC) as usize
    }
}

/// Up to four triangles: their corners in SoA lanes and each lane's geometry and
/// primitive ids (`NO_PRIM` for padding, whose NaN corners never hit), so a hit is named
/// without reading anything else. (A leaf reference flagged `QUADRICS` names an entry of
/// [`Bvh::quadrics`] instead.)
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct Leaf {
    corners: Triangles4,
    geom: [u32; 4],
    prim: [u32; 4],
}

const NO_PRIM: u32 = u32::MAX;

/// A primitive that is not a triangle of this level: one of a list of quadrics, or an
/// instance whose mesh has its own bottom-level BVH.
enum Quadric {
    /// The primitive of `shapes[i]` (a copy of the scene's sphere or cylinder list),
    /// tested by [`Shape::intersect`].
    Listed(usize),
    Instance(Arc<Bvh>, Transform),
}

pub struct Bvh {
    nodes: Vec<Node>,
    leaves: Vec<Leaf>,
    /// The primitives that are no triangle: geometry id, primitive id, what it is.
    quadrics: Vec<(u32, u32, Quadric)>,
    shapes: Vec<Shape>,
    /// A deliberate bug the tests switch on, to show that crossval catches it.
    #[cfg(test)]
    mutation: tests::Mutation,
}

/// The primitives of one level before building.
#[derive(Default)]
struct Input {
    prims: Vec<Prim>,
    refs: Vec<build::PrimRef>,
    quadrics: Vec<(u32, u32, Quadric)>,
    shapes: Vec<Shape>,
}

impl Input {
    /// Room for `n` more primitives, allocated fallibly.
    fn reserve(&mut self, n: usize) -> Result<(), String> {
        try_grow(&mut self.prims, n, "the BVH's primitives")?;
        try_grow(&mut self.refs, n, "the BVH's primitive references")
    }

    fn add_mesh(&mut self, g: u32, m: &Mesh) {
        for p in 0..m.triangles().len() {
            let b = m.triangle_bounds(p);
            self.prims.push(Prim { geom: g, prim: p as u32, slot: 0 });
            self.refs.push(build::PrimRef::new(&b, self.refs.len() as u32, false));
        }
    }

    fn add_quadric(&mut self, g: u32, p: u32, q: Quadric, b: Aabb) {
        self.prims.push(Prim { geom: g, prim: p, slot: QUADRIC | self.quadrics.len() as u32 });
        self.refs.push(build::PrimRef::new(&b, self.refs.len() as u32, true));
        self.quadrics.push((g, p, q));
    }

    /// Builds the tree and fills its leaves; `corners` gives a
    /// triangle primitive's three corners.
    /// Fails only when memory cannot be had (every buffer is allocated fallibly).
    fn finish(self, corners: impl Fn(&Prim) -> [Vec3; 3] + Sync) -> Result<Bvh, String> {
        let Input { prims, refs, quadrics, shapes } = self;
        let (nodes, leaves) =
            if prims.is_empty() { (Vec::new(), Vec::new()) } else { Self::tree(&prims, refs, corners)? };
        Ok(Bvh {
            nodes,
            leaves,
            quadrics,
            shapes,
            #[cfg(test)]
            mutation: tests::Mutation::None,
        })
    }

    /// The nodes and triangle leaves over `prims` (at least one), `refs` their
    /// references.
    fn tree(
        prims: &[Prim],
        refs: Vec<build::PrimRef>,
        corners: impl Fn(&Prim) -> [Vec3; 3] + Sync,
    ) -> Result<(Vec<Node>, Vec<Leaf>), String> {
        let build::Tree { nodes: binary, order, leaves: leaf_count } = build::build(refs)?;
        let quadric = |first: u32| {
            let p = &prims[order[first as usize] as usize];
            p.is_quadric().then(|| p.quadric() as u32)
        };
        let (nodes, ranges) = wide::collapse(&binary, leaf_count, quadric)?;
        // The binary tree is done with before the leaves take their memory.
        drop(binary);
        // The triangle leaves, in parallel, written straight into their preallocated array.
        let mut leaves: Vec<Leaf> = try_with_capacity(ranges.len(), "the BVH's leaves")?;
        leaves.par_extend(ranges.par_iter().map(|&(first, count)| {
            let mut leaf = Leaf { corners: [[Vec4::NAN; 3]; 3], geom: [0; 4], prim: [NO_PRIM; 4] };
            for l in 0..count as usize {
                let p = &prims[order[first as usize + l] as usize];
                (leaf.geom[l], leaf.prim[l]) = (p.geom, p.prim);
                for (c, corner) in corners(p).iter().enumerate() {
                    for k in 0..3 {
                        leaf.corners[c][k][l] = corner[k];
                    }
                }
            }
            leaf
        }));
        Ok((nodes, leaves))
    }
}

impl Bvh {
    /// Builds the hierarchy over every primitive of `geometry` (at most
    /// [`MAX_PRIMITIVES`]; `accel::build` checks). Each mesh shared by instances gets one
    /// bottom-level BVH of its own (object space); every instance is one primitive of this
    /// top level, with its world bounds. Fails only when memory cannot be had.
    pub fn new(geometry: &Geometry) -> Result<Bvh, String> {
        let mut input = Input::default();
        input.reserve(
            geometry.shapes.iter().map(|s| if let Shape::Instance(_) = s { 1 } else { s.len() }).sum(),
        )?;
        let mut children: HashMap<*const Mesh, Arc<Bvh>> = HashMap::new();
        for (g, shape) in geometry.shapes.iter().enumerate() {
            let g = g as u32;
            match shape {
                Shape::Mesh(m) => input.add_mesh(g, m),
                Shape::Spheres(_) | Shape::Cylinders(_) => {
                    let k = input.shapes.len();
                    for p in 0..shape.len() {
                        input.add_quadric(g, p as u32, Quadric::Listed(k), shape.bounds(p));
                    }
                    input.shapes.push(shape.clone());
                }
                Shape::Instance(i) => {
                    let child = match children.get(&Arc::as_ptr(&i.mesh)) {
                        Some(child) => Arc::clone(child),
                        None => {
                            let child = Arc::new(Bvh::over_mesh(&i.mesh)?);
                            children.insert(Arc::as_ptr(&i.mesh), Arc::clone(&child));
                            child
                        }
                    };
                    input.add_quadric(g, 0, Quadric::Instance(child, i.transform), i.bounds());
                }
            }
        }
        input.finish(|p| match &geometry.shapes[p.geom as usize] {
            Shape::Mesh(m) => m.corners(p.prim as usize),
            _ => unreachable!("only meshes hold triangles"),
        })
    }

    /// A bottom-level hierarchy over one object-space mesh (geometry id 0).
    fn over_mesh(mesh: &Mesh) -> Result<Bvh, String> {
        let mut input = Input::default();
        input.reserve(mesh.triangles().len())?;
        input.add_mesh(0, mesh);
        input.finish(|p| mesh.corners(p.prim as usize))
    }
}

impl Accel for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        traverse::traverse::<false>(self, ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        traverse::traverse::<true>(self, ray).is_some()
    }
}
