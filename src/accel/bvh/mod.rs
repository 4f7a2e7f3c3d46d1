//! The in-house bounding volume hierarchy over all primitives of a scene.
//!
//! Two builders, chosen by the build quality: binned SAH as a binary tree ([`build`]),
//! collapsed into 8-wide nodes; and the fast linear build over Morton codes ([`morton`]),
//! which writes the wide nodes directly. Leaves hold up to four triangles. The tree takes
//! one of two forms, chosen by the memory budget ([`Tree`]): wide nodes ([`wide`], 256
//! bytes: child boxes in structure-of-arrays form and the children's front-to-back order
//! per ray octant) over leaves with the triangles' corners copied ([`Leaf`], 176 bytes, one
//! load per leaf); or the lean form (compact): quantized nodes ([`quantized`], 96 bytes)
//! whose leaves are ranges of the primitive order, the primitives' ids in leaf order (4
//! bytes a primitive; the corners are read from the mesh's own arrays). Both builders make
//! that order anyway (the sorted Morton codes, the SAH tree's leaf order): the lean form
//! copies nothing else. Spheres, cylinders and mesh instances keep their own definition
//! (flagged in a wide leaf reference; ids past the triangles' in the order). [`traverse`]
//! walks the tree (AVX2 or SSE2, chosen at run time) and, for shadow rays, stops at the
//! first hit.
//!
//! Primitives are numbered once for the whole build: the meshes' triangles, mesh after
//! mesh ([`Span`]), then the quadrics.

mod build;
mod emit;
pub mod file;
mod morton;
mod packet;
mod prefetch;
mod quantized;
mod store;
#[cfg(test)]
mod tests;
mod traverse;
mod treelet;
mod validate;
mod wide;

use super::{Accel, BuildMode, BuildQuality};
use crate::geometry::{Aabb, Geometry, Mesh, PerMesh, Shape, Transform, Triangles4};
use crate::math::Vec3;
use crate::memory::{try_grow, try_with_capacity};
use crate::ray::{Hit, Ray};
use arrayvec::ArrayVec;
use emit::WideNode;
use quantized::QNode;
use rayon::prelude::*;
use std::marker::PhantomData;
use std::ops::Range;
use std::sync::Arc;
use store::Store;
use wide::Node;

/// The most primitives one BVH holds: a lean leaf reference keeps 29 bits of order
/// position ([`quantized::FIRST`]), and the SAH build's node array, `2n − 1` entries, stays
/// inside 32 bits.
pub const MAX_PRIMITIVES: usize = 1 << 29;

/// Up to four triangles: their corners in SoA lanes and each lane's geometry and
/// primitive ids (`NO_PRIM` for padding, whose NaN corners never hit), so a hit is named
/// without reading anything else. (A leaf reference flagged `QUADRICS` names an entry of
/// [`Bvh::quadrics`] instead.)
#[derive(Clone, Copy, Debug, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C, align(16))]
pub(super) struct Leaf {
    corners: Triangles4,
    geom: [u32; 4],
    prim: [u32; 4],
}

const NO_PRIM: u32 = u32::MAX;

/// A tree in one of the two forms.
enum Tree {
    /// Wide nodes over leaves with the corners copied: fastest to test.
    Wide { nodes: Store<Node>, leaves: Store<Leaf> },
    /// Quantized nodes over ranges of `order`, the primitives' ids in leaf order (a leaf
    /// of a quadric or an instance holds that one id), whose corners the traversal reads
    /// from the meshes (`Bvh::gather`).
    Lean { nodes: Store<QNode>, order: Store<u32> },
}

impl Tree {
    /// The empty tree of the form for `compact`.
    fn empty(compact: bool) -> Tree {
        match compact {
            false => Tree::Wide { nodes: Store::Owned(Vec::new()), leaves: Store::Owned(Vec::new()) },
            true => Tree::Lean { nodes: Store::Owned(Vec::new()), order: Store::Owned(Vec::new()) },
        }
    }

    /// Hands back the pages of nodes `nodes` and leaves `leaves` (a lean tree's order
    /// positions) of a mapped tree (see [`Store::release`]).
    fn release(&self, nodes: Range<usize>, leaves: Range<usize>) {
        match self {
            Tree::Wide { nodes: n, leaves: l } => (n.release(nodes), l.release(leaves)),
            Tree::Lean { nodes: n, order } => (n.release(nodes), order.release(leaves)),
        };
    }

    fn node_count(&self) -> usize {
        match self {
            Tree::Wide { nodes, .. } => nodes.len(),
            Tree::Lean { nodes, .. } => nodes.len(),
        }
    }
}

/// The triangles of one mesh: ids `start..start + triangles.len()`.
struct Span {
    start: u32,
    geom: u32,
    positions: Arc<Vec<Vec3>>,
    triangles: Arc<Vec<[u32; 3]>>,
}

/// A primitive that is not a triangle of this level: one of a list of quadrics, or an
/// instance whose mesh has its own bottom-level BVH.
enum Quadric {
    /// The primitive of `shapes[i]` (a copy of the scene's sphere or cylinder list),
    /// tested by [`Shape::intersect`].
    Listed(usize),
    Instance(Arc<Bvh>, Transform),
}

pub struct Bvh {
    tree: Tree,
    spans: Vec<Span>,
    /// The triangles of all spans: primitive ids from here on name quadrics.
    triangles: u32,
    /// The primitives that are no triangle: geometry id, primitive id, what it is.
    quadrics: Vec<(u32, u32, Quadric)>,
    shapes: Vec<Shape>,
    /// A deliberate bug the tests switch on, to show that crossval catches it.
    #[cfg(test)]
    mutation: tests::Mutation,
}

/// Where a level's tree comes from: built over the level's input, or read from a file.
type Trees<'a> = dyn FnMut(&Input) -> Result<Tree, String> + 'a;

/// The primitives of one level before building.
struct Input {
    spans: Vec<Span>,
    /// Each span's mesh bounds.
    span_bounds: Vec<Aabb>,
    /// The bounds of all quadrics.
    quadric_extent: Aabb,
    triangles: u32,
    quadrics: Vec<(u32, u32, Quadric)>,
    quadric_bounds: Vec<Aabb>,
    shapes: Vec<Shape>,
}

impl Default for Input {
    fn default() -> Input {
        Input {
            spans: Vec::new(),
            span_bounds: Vec::new(),
            quadric_extent: Aabb::EMPTY,
            triangles: 0,
            quadrics: Vec::new(),
            quadric_bounds: Vec::new(),
            shapes: Vec::new(),
        }
    }
}

/// A leaf layout: how a leaf is made from its triangles' ids, and the nodes above it.
trait Layout: Sized + Send + Sync + bytemuck::Pod {
    type Node: WideNode;
    /// Whether leaves are ranges of the primitive order (nothing is written per leaf).
    const RANGES: bool;
    /// Writes the leaf of triangles `ids` (1 to 4) into `leaf` (in place: a leaf is
    /// written once, into the final array); returns its bounds.
    fn make(input: &Input, ids: &[u32], leaf: &mut Self) -> Aabb;
}

impl Layout for Leaf {
    type Node = Node;
    const RANGES: bool = false;

    fn make(input: &Input, ids: &[u32], leaf: &mut Leaf) -> Aabb {
        let mut bounds = Aabb::EMPTY;
        for l in 0..4 {
            let Some(&id) = ids.get(l) else {
                (leaf.geom[l], leaf.prim[l]) = (0, NO_PRIM);
                for corner in &mut leaf.corners {
                    for axis in corner {
                        axis[l] = f32::NAN;
                    }
                }
                continue;
            };
            let s = span_of(&input.spans, id);
            (leaf.geom[l], leaf.prim[l]) = (s.geom, id - s.start);
            for (c, corner) in s.corners(id).into_iter().enumerate() {
                bounds = bounds.grow(corner);
                for k in 0..3 {
                    leaf.corners[c][k][l] = corner[k];
                }
            }
        }
        bounds
    }
}

/// The lean form: a leaf is its range of the order, nothing of its own.
impl Layout for () {
    type Node = QNode;
    const RANGES: bool = true;

    fn make(input: &Input, ids: &[u32], _: &mut ()) -> Aabb {
        ids.iter().fold(Aabb::EMPTY, |b, &id| b.union(input.bounds(id)))
    }
}

/// The input as the Morton build sees it, making leaves in layout `L`.
struct Making<'a, L> {
    input: &'a Input,
    layout: PhantomData<L>,
}

impl<L: Layout> morton::Prims for Making<'_, L> {
    type Leaf = L;
    type Node = L::Node;
    const RANGES: bool = L::RANGES;

    /// Each mesh's triangles, then all quadrics.
    fn groups(&self) -> Result<Vec<morton::Group>, String> {
        let input = self.input;
        let mut groups = try_with_capacity(input.spans.len() + 1, "the BVH's groups")?;
        let meshes = input.spans.iter().zip(&input.span_bounds);
        groups.extend(
            meshes.map(|(s, &bounds)| morton::Group {
                ids: s.start..s.start + s.triangles.len() as u32,
                bounds,
            }),
        );
        groups.push(morton::Group { ids: input.triangles..input.count(), bounds: input.quadric_extent });
        groups.retain(|g| !g.ids.is_empty());
        Ok(groups)
    }

    fn bounds(&self, id: u32) -> Aabb {
        self.input.bounds(id)
    }

    fn centres(&self, ids: Range<u32>, mut f: impl FnMut(Vec3)) {
        let input = self.input;
        if ids.start >= input.triangles {
            ids.for_each(|id| f(input.bounds(id).centre()));
            return;
        }
        let s = span_of(&input.spans, ids.start);
        let (positions, range) =
            (&s.positions[..], (ids.start - s.start) as usize..(ids.end - s.start) as usize);
        for t in &s.triangles[range] {
            let [a, b, c] = t.map(|k| positions[k as usize]);
            f((a.min(b).min(c) + a.max(b).max(c)) * 0.5);
        }
    }

    fn quadric(&self, id: u32) -> Option<u32> {
        self.input.quadric(id)
    }

    fn leaf(&self, ids: &[u32], leaf: &mut L) -> Aabb {
        L::make(self.input, ids, leaf)
    }

    fn prefetch(&self, id: u32, corners: bool) {
        self.input.prefetch(id, corners);
    }
}

/// The span that holds triangle `id`.
fn span_of(spans: &[Span], id: u32) -> &Span {
    match spans {
        [one] => one,
        _ => &spans[spans.partition_point(|s| s.start <= id) - 1],
    }
}

impl Span {
    /// The corners of triangle `id` (of this span).
    fn corners(&self, id: u32) -> [Vec3; 3] {
        self.triangles[(id - self.start) as usize].map(|k| self.positions[k as usize])
    }
}

impl Input {
    fn add_mesh(&mut self, g: u32, m: &Mesh) {
        let start = self.triangles;
        self.triangles += m.triangles().len() as u32;
        let (positions, triangles) = (Arc::clone(m.padded_positions()), Arc::clone(m.shared_triangles()));
        self.spans.push(Span { start, geom: g, positions, triangles });
        self.span_bounds.push(m.bounds());
    }

    fn add_quadric(&mut self, g: u32, p: u32, q: Quadric, b: Aabb) -> Result<(), String> {
        try_grow(&mut self.quadrics, 1, "the BVH's primitives")?;
        try_grow(&mut self.quadric_bounds, 1, "the BVH's primitives")?;
        self.quadrics.push((g, p, q));
        self.quadric_bounds.push(b);
        self.quadric_extent = self.quadric_extent.union(b);
        Ok(())
    }

    fn count(&self) -> u32 {
        self.triangles + self.quadrics.len() as u32
    }

    /// Hints that triangle `id`'s vertex indices (`corners: false`) or its corners will
    /// soon be read; nothing for other primitives.
    fn prefetch(&self, id: u32, corners: bool) {
        if id >= self.triangles {
            return;
        }
        let s = span_of(&self.spans, id);
        let t = &s.triangles[(id - s.start) as usize];
        if corners {
            t.iter().for_each(|&k| crate::prefetch::prefetch(&s.positions[k as usize]));
        } else {
            crate::prefetch::prefetch(t);
        }
    }

    /// For a primitive that is no triangle (ids from `triangles` on), its quadric index.
    fn quadric(&self, id: u32) -> Option<u32> {
        id.checked_sub(self.triangles)
    }

    /// Primitive `id`'s bounds.
    fn bounds(&self, id: u32) -> Aabb {
        match self.quadric(id) {
            Some(q) => self.quadric_bounds[q as usize],
            None => span_of(&self.spans, id).corners(id).iter().fold(Aabb::EMPTY, |b, &p| b.grow(p)),
        }
    }

    /// The tree built in `mode`, its leaves filled. Fails only when memory cannot be had
    /// (every buffer is allocated fallibly).
    fn built(&self, mode: BuildMode) -> Result<Tree, String> {
        Ok(match (self.count(), mode.compact) {
            (0, compact) => Tree::empty(compact),
            (_, false) => {
                let (nodes, leaves, _) = self.tree::<Leaf>(mode.quality)?;
                Tree::Wide { nodes: Store::Owned(nodes), leaves: Store::Owned(leaves) }
            }
            (_, true) => {
                let (nodes, _, order) = self.tree::<()>(mode.quality)?;
                Tree::Lean { nodes: Store::Owned(nodes), order: Store::Owned(order) }
            }
        })
    }

    /// This level's hierarchy with the tree that `tree` gives for it.
    fn finish(self, tree: &mut Trees) -> Result<Bvh, String> {
        let tree = tree(&self)?;
        let Input { spans, quadrics, shapes, triangles, .. } = self;
        Ok(Bvh {
            tree,
            spans,
            triangles,
            quadrics,
            shapes,
            #[cfg(test)]
            mutation: tests::Mutation::None,
        })
    }

    /// The nodes, the triangle leaves (in layout `L`) and, for ranges, the primitive order
    /// over the primitives (at least one).
    fn tree<L: Layout>(&self, quality: BuildQuality) -> Result<Built<L>, String> {
        match quality {
            BuildQuality::Fast => morton::build(&Making::<L> { input: self, layout: PhantomData }),
            BuildQuality::Full => self.sah(),
        }
    }

    /// The binned SAH build: the binary tree, collapsed into wide nodes.
    fn sah<L: Layout>(&self) -> Result<Built<L>, String> {
        let count = self.count();
        let mut refs = try_with_capacity(count as usize, "the BVH's primitive references")?;
        // The corners are read in id order, at scattered places: asked for ahead (the
        // vertex indices are read in order, which the hardware prefetches by itself).
        refs.par_extend((0..count).into_par_iter().map(|k| {
            self.prefetch(k.saturating_add(prefetch::CORNERS_AHEAD as u32), true);
            build::PrimRef::new(&self.bounds(k), k, self.quadric(k).is_some())
        }));
        let build::Tree { nodes: binary, order, refs } = build::build(refs)?;
        let collapse = Collapse::<L> { binary: &binary, order: &order, input: self, layout: PhantomData };
        // The leaves take the references' memory (at 32 bytes a primitive, most of theirs).
        let (nodes, leaves) = emit::emit(&collapse, (0, 0), refs)?;
        Ok((nodes, leaves, if L::RANGES { order } else { Vec::new() }))
    }
}

/// A built tree's nodes, leaves and (for ranges) primitive order.
type Built<L> = (Vec<<L as Layout>::Node>, Vec<L>, Vec<u32>);

/// The binary SAH tree as the emitter sees it: a part is a binary node and its depth.
struct Collapse<'a, L> {
    binary: &'a [build::BuildNode],
    order: &'a [u32],
    input: &'a Input,
    layout: PhantomData<L>,
}

/// Binary levels from the root whose wide nodes build their children in parallel: about
/// 2⁶ subtrees per level below, plenty for load balance.
const PARALLEL_DEPTH: u32 = 6;

impl<L: Layout> emit::Source for Collapse<'_, L> {
    type Part = (u32, u32);
    type Leaf = L;
    type Node = L::Node;
    const RANGES: bool = L::RANGES;

    fn range(&self, (b, _): (u32, u32)) -> (u32, u32) {
        self.binary[b as usize].leaf_range().expect("a leaf")
    }

    fn is_leaf(&self, (b, _): (u32, u32)) -> bool {
        self.binary[b as usize].leaf_range().is_some()
    }

    fn kids(&self, (b, depth): (u32, u32)) -> ArrayVec<(u32, u32), { wide::WIDTH }> {
        if self.is_leaf((b, depth)) {
            return [(b, depth)].into_iter().collect();
        }
        wide::open(self.binary, b as usize)
            .into_iter()
            .map(|(k, levels)| (k as u32, depth + levels))
            .collect()
    }

    fn quadric(&self, (b, _): (u32, u32)) -> Option<(u32, Aabb)> {
        let node = &self.binary[b as usize];
        let (first, _) = node.leaf_range()?;
        self.input.quadric(self.order[first as usize]).map(|q| (q, node.bounds))
    }

    fn leaf(&self, (b, _): (u32, u32), leaf: &mut L) -> Aabb {
        let (first, count) = self.binary[b as usize].leaf_range().expect("a leaf");
        let range = first as usize..(first + count) as usize;
        // Leaves are made in the order's order ([`wide::open`] keeps a node's lanes left
        // to right), but for the few direct leaves of the nodes built in parallel.
        let id = |i: usize| self.order.get(i).copied();
        prefetch::ahead(range.clone(), id, |id, corners| self.input.prefetch(id, corners));
        L::make(self.input, &self.order[range], leaf)
    }

    fn parallel(&self, (_, depth): (u32, u32)) -> bool {
        depth < PARALLEL_DEPTH
    }

    /// A binary node by its index: the depth only decides [`Self::parallel`], false for
    /// every recorded part (all at [`PARALLEL_DEPTH`] or deeper).
    fn record(&self, (b, _): (u32, u32)) -> u32 {
        b
    }

    fn start(&self, _: (u32, u32)) -> u32 {
        0
    }

    fn restore(&self, _: u32, b: u32) -> (u32, u32) {
        (b, PARALLEL_DEPTH)
    }
}

impl Bvh {
    /// Builds the hierarchy over every primitive of `geometry` (at most
    /// [`MAX_PRIMITIVES`]; `accel::build` checks) in `mode`. Each mesh shared by instances
    /// gets one bottom-level BVH of its own (object space); every instance is one primitive
    /// of this top level, with its world bounds. Fails only when memory cannot be had.
    pub fn new(geometry: &Geometry, mode: BuildMode) -> Result<Bvh, String> {
        Bvh::assemble(geometry, &mut |input: &Input| input.built(mode))
    }

    /// The hierarchy over `geometry` whose levels' trees `tree` gives, in order: each
    /// instanced mesh's as the scene first uses it, then the top level's (built, or read
    /// from a file).
    fn assemble(geometry: &Geometry, tree: &mut Trees) -> Result<Bvh, String> {
        let mut input = Input::default();
        let mut children = PerMesh::default();
        for (g, shape) in geometry.shapes.iter().enumerate() {
            let g = g as u32;
            match shape {
                Shape::Mesh(m) => input.add_mesh(g, m),
                Shape::Spheres(_) | Shape::Cylinders(_) => {
                    let k = input.shapes.len();
                    for p in 0..shape.len() {
                        input.add_quadric(g, p as u32, Quadric::Listed(k), shape.bounds(p))?;
                    }
                    input.shapes.push(shape.clone());
                }
                Shape::Instance(i) => {
                    let child = children.get_or_make(&i.mesh, |m| {
                        // A bottom-level hierarchy over one object-space mesh (geometry id 0).
                        let mut input = Input::default();
                        input.add_mesh(0, m);
                        input.finish(tree)
                    })?;
                    input.add_quadric(g, 0, Quadric::Instance(child, i.transform), i.bounds())?;
                }
            }
        }
        input.finish(tree)
    }

    /// The corners of triangle `id` and its geometry and primitive ids.
    fn triangle(&self, id: u32) -> ([Vec3; 3], (u32, u32)) {
        (span_of(&self.spans, id).corners(id), self.name_of(id))
    }

    /// The geometry and primitive ids of triangle `id`.
    fn name_of(&self, id: u32) -> (u32, u32) {
        let s = span_of(&self.spans, id);
        (s.geom, id - s.start)
    }
}

impl Accel for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        traverse::traverse::<false>(self, ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        traverse::traverse::<true>(self, ray).is_some()
    }

    /// In packets ([`packet`]): the single walk's answers but at ties and box-boundary
    /// grazes, where the order of the visits decides.
    fn intersect_all(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        for (rays, hits) in rays.chunks(packet::PACKET).zip(hits.chunks_mut(packet::PACKET)) {
            hits.copy_from_slice(&packet::trace::<false>(self, rays));
        }
    }

    fn occluded_all(&self, rays: &[Ray], blocked: &mut [bool]) {
        for (rays, blocked) in rays.chunks(packet::PACKET).zip(blocked.chunks_mut(packet::PACKET)) {
            for (b, hit) in blocked.iter_mut().zip(packet::trace::<true>(self, rays)) {
                *b = hit.is_some();
            }
        }
    }
}
