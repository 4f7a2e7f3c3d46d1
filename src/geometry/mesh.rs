//! Triangle meshes in flat arrays, in world space.

use super::{Aabb, Transform};
use crate::math::{Vec2, Vec3};
use crate::shader::ShaderId;

/// Indexed triangles. `normals` and `uvs`, when present, have one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    pub shader: ShaderId,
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

    /// Flat normal of triangle `i`: `normalize((p1 − p0) × (p2 − p0))`.
    pub fn face_normal(&self, i: usize) -> Vec3 {
        let [p0, p1, p2] = self.corners(i);
        (p1 - p0).cross(p2 - p0).normalize_or_zero()
    }

    /// Texture coordinates at barycentrics `(u, v)` of triangle `i`, if the mesh has any.
    pub fn uv(&self, i: usize, u: f32, v: f32) -> Option<Vec2> {
        let t = self.uvs.as_ref()?;
        let [a, b, c] = self.triangles[i].map(|k| t[k as usize]);
        Some((1.0 - u - v) * a + u * b + v * c)
    }

    /// At barycentrics `(u, v)` of triangle `i`: the point `(1 − u − v)p0 + u·p1 + v·p2`,
    /// the shading normal — the interpolation `(1 − u − v)n0 + u·n1 + v·n2`, normalized, or
    /// the flat normal without vertex normals — and the flat normal (as [`Mesh::face_normal`]).
    pub fn surface(&self, i: usize, u: f32, v: f32) -> (Vec3, Vec3, Vec3) {
        let [a, b, c] = self.corners(i);
        let p = (1.0 - u - v) * a + u * b + v * c;
        let ng = (b - a).cross(c - a).normalize_or_zero();
        let n = match &self.normals {
            Some(normals) => {
                let [na, nb, nc] = self.triangles[i].map(|k| normals[k as usize]);
                ((1.0 - u - v) * na + u * nb + v * nc).normalize_or_zero()
            }
            None => ng,
        };
        (p, n, ng)
    }

    /// Bounds of all positions.
    pub fn bounds(&self) -> Aabb {
        self.positions.iter().fold(Aabb::EMPTY, |b, p| b.grow(*p))
    }
}
