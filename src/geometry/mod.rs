//! Scene geometry in the form the accelerators consume, and the exact ray–primitive tests
//! that both the in-house accelerators and Embree's user-geometry callbacks call.
//!
//! A [`Geometry`] is a list of [`Shape`]s; a shape's index is the `geom` of a
//! [`Hit`](crate::ray::Hit) and the position inside it is the `prim`. Triangles (meshes,
//! boxes) are stored in world space; quadrics keep their object-space definition and a
//! [`Transform`], and are intersected in object space as the original framework did. A
//! mesh file used by several surfaces is loaded once and shared by [`Instance`]s, each
//! placing the object-space mesh with its own transform.

mod aabb;
mod cuboid;
mod cylinder;
mod mesh;
mod per_mesh;
mod sphere;
mod transform;
mod triangle;

pub use aabb::Aabb;
pub use cuboid::cuboid_mesh;
pub use cylinder::Cylinder;
pub use mesh::{Mesh, MeshArrays};
pub use per_mesh::PerMesh;
pub use sphere::Sphere;
pub use transform::Transform;

use crate::math::Vec3;
use crate::ray::Ray;
use std::sync::Arc;

/// One placement of a shared object-space mesh.
#[derive(Clone, Debug)]
pub struct Instance {
    pub mesh: Arc<Mesh>,
    pub transform: Transform,
}

impl Instance {
    /// World-space bounds: the mesh's object box through the transform.
    pub fn bounds(&self) -> Aabb {
        self.mesh.bounds().transformed(&self.transform.world_from_object)
    }
}
pub use triangle::{intersect_triangle, Hits4, TriangleRay, Triangles4};

/// One entry of the scene's geometry list.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A triangle mesh in world space (OBJ meshes and boxes).
    Mesh(Mesh),
    /// All spheres of the scene; each sphere is one primitive.
    Spheres(Vec<Sphere>),
    /// All cylinders of the scene.
    Cylinders(Vec<Cylinder>),
    /// A shared mesh placed by a transform; its primitives are the mesh's triangles.
    Instance(Instance),
}

impl Shape {
    /// Number of primitives (triangles or spheres).
    pub fn len(&self) -> usize {
        match self {
            Shape::Mesh(m) => m.triangles().len(),
            Shape::Spheres(s) => s.len(),
            Shape::Cylinders(c) => c.len(),
            Shape::Instance(i) => i.mesh.triangles().len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// World bounds of primitive `prim`.
    pub fn bounds(&self, prim: usize) -> Aabb {
        match self {
            Shape::Mesh(m) => m.triangle_bounds(prim),
            Shape::Spheres(s) => s[prim].bounds(),
            Shape::Cylinders(c) => c[prim].bounds(),
            Shape::Instance(i) => i.mesh.triangle_bounds(prim).transformed(&i.transform.world_from_object),
        }
    }

    /// The exact test of primitive `prim`, the one every accelerator calls (the naive scan,
    /// the BVH's quadric leaves, Embree's user-geometry callbacks; triangles in bulk go
    /// through [`TriangleRay::intersect4`], the same test). Returns `t`, uv and the
    /// geometric normal as [`Hit`](crate::ray::Hit) holds them (zero for quadrics).
    pub fn intersect(&self, prim: usize, ray: &Ray) -> Option<(f32, [f32; 2], Vec3)> {
        let quadric = |t: Option<f32>| t.map(|t| (t, [0.0; 2], Vec3::ZERO));
        match self {
            Shape::Mesh(m) => {
                let [a, b, c] = m.corners(prim);
                intersect_triangle(ray, a, b, c)
            }
            Shape::Spheres(s) => quadric(s[prim].intersect(ray)),
            Shape::Cylinders(c) => quadric(c[prim].intersect(ray)),
            Shape::Instance(i) => {
                let [a, b, c] = i.mesh.corners(prim);
                intersect_triangle(&i.transform.object_ray(ray), a, b, c)
            }
        }
    }
}

/// All shapes of a scene.
#[derive(Clone, Debug, Default)]
pub struct Geometry {
    pub shapes: Vec<Shape>,
}

impl Geometry {
    /// World-space bounds of everything.
    pub fn bounds(&self) -> Aabb {
        self.shapes.iter().fold(Aabb::EMPTY, |b, s| match s {
            Shape::Mesh(m) => b.union(m.bounds()),
            Shape::Spheres(s) => s.iter().fold(b, |b, s| b.union(s.bounds())),
            Shape::Cylinders(c) => c.iter().fold(b, |b, c| b.union(c.bounds())),
            Shape::Instance(i) => b.union(i.bounds()),
        })
    }

    /// Total number of primitives over all shapes (instanced triangles counted per instance).
    pub fn primitive_count(&self) -> usize {
        self.shapes.iter().map(Shape::len).sum()
    }
}
