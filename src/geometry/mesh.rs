//! Triangle meshes in flat arrays, in world space.

use super::{Aabb, Transform};
use crate::math::{Vec2, Vec3};

/// Indexed triangles. `normals` and `uvs`, when present, have one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
}

impl Mesh {
    /// The three corners of triangle `i`.
    pub fn corners(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|k| self.positions[k as usize])
    }

    /// The mesh moved to world space: points by `M`, normals by `(M⁻¹)ᵀ`.
    pub fn transformed(mut self, t: &Transform) -> Mesh {
        if *t == Transform::IDENTITY {
            return self;
        }
        self.positions.iter_mut().for_each(|p| *p = t.point(*p));
        if let Some(normals) = &mut self.normals {
            normals.iter_mut().for_each(|n| *n = t.normal(*n));
        }
        self
    }

    /// The per-vertex `values` interpolated at barycentrics `(u, v)` of triangle `i`:
    /// `(1 − u − v)·a + u·b + v·c`.
    fn interpolate<T>(&self, values: &[T], i: usize, u: f32, v: f32) -> T
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f32, Output = T>,
    {
        let [a, b, c] = self.triangles[i].map(|k| values[k as usize]);
        a * (1.0 - u - v) + b * u + c * v
    }

    /// Texture coordinates at barycentrics `(u, v)` of triangle `i`, if the mesh has any.
    pub fn uv(&self, i: usize, u: f32, v: f32) -> Option<Vec2> {
        Some(self.interpolate(self.uvs.as_ref()?, i, u, v))
    }

    /// The unit shading normal at barycentrics `(u, v)` of triangle `i`, interpolated from
    /// the vertex normals, if the mesh has any (without, meshes are flat-shaded). `None`
    /// also where the interpolated normal is (nearly) zero, e.g. between opposite vertex
    /// normals: the caller then shades with the geometric normal.
    pub fn interpolated_normal(&self, i: usize, u: f32, v: f32) -> Option<Vec3> {
        self.interpolate(self.normals.as_ref()?, i, u, v).try_normalize()
    }

    /// Bounds of triangle `i`.
    pub fn triangle_bounds(&self, i: usize) -> Aabb {
        self.corners(i).iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
    }

    /// Bounds of all positions.
    pub fn bounds(&self) -> Aabb {
        self.positions.iter().fold(Aabb::EMPTY, |b, p| b.grow(*p))
    }
}
