//! Triangle meshes in flat arrays.
//!
//! The vertex and index arrays of a [`Mesh`] are immutable and reference-counted, so an
//! accelerator can read them in place (Embree's shared buffers) and hold them for as long
//! as it lives: the arrays exist once in memory, however many structures use them.

use super::{Aabb, Transform, Triangles4};
use crate::math::{Vec2, Vec3};
use crate::memory::try_grow;
use rayon::prelude::*;
use std::sync::Arc;

/// Indexed triangles as files and boxes produce them, before they become a [`Mesh`].
/// `normals` and `uvs`, when present, have one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshArrays {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
}

impl MeshArrays {
    /// The mesh of these arrays. The position array gets one padding entry (grown
    /// fallibly; a loader that reserves one more position than it reads never reallocates
    /// here), which accelerators may read past the last vertex: Embree loads each vertex
    /// with one 16-byte read.
    pub fn finish(self) -> Result<Mesh, String> {
        let MeshArrays { mut positions, triangles, normals, uvs } = self;
        try_grow(&mut positions, 1, "the mesh's vertices")?;
        let bounds = bounds(&positions);
        positions.push(Vec3::ZERO);
        Ok(Mesh {
            padded_positions: Arc::new(positions),
            triangles: Arc::new(triangles),
            normals,
            uvs,
            bounds,
        })
    }
}

/// Indexed triangles. `normals` and `uvs`, when present, have one entry per position.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// The positions, then one padding entry (see [`MeshArrays::finish`]).
    padded_positions: Arc<Vec<Vec3>>,
    triangles: Arc<Vec<[u32; 3]>>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    /// The bounds of the positions.
    bounds: Aabb,
}

/// The bounds of `positions` (in parallel blocks).
fn bounds(positions: &[Vec3]) -> Aabb {
    positions
        .par_chunks(1 << 16)
        .map(|block| block.iter().fold(Aabb::EMPTY, |b, p| b.grow(*p)))
        .reduce(|| Aabb::EMPTY, Aabb::union)
}

impl Mesh {
    /// The vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.padded_positions[..self.padded_positions.len() - 1]
    }

    /// The positions followed by one padding entry, shared (for Embree's buffers).
    pub fn padded_positions(&self) -> &Arc<Vec<Vec3>> {
        &self.padded_positions
    }

    /// The triangles' vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The triangles, shared (for Embree's buffers).
    pub fn shared_triangles(&self) -> &Arc<Vec<[u32; 3]>> {
        &self.triangles
    }

    /// The three corners of triangle `i`.
    pub fn corners(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|k| self.padded_positions[k as usize])
    }

    /// Triangles `first..first + 4` in SoA lanes for the four-wide test (NaN lanes past
    /// the end, which never hit).
    pub fn corners4(&self, first: usize) -> Triangles4 {
        let mut lanes = [[[f32::NAN; 4]; 3]; 3];
        let end = self.triangles.len().min(first + 4);
        for (l, triangle) in self.triangles[first..end].iter().enumerate() {
            for (c, &v) in triangle.iter().enumerate() {
                let p = self.padded_positions[v as usize];
                (lanes[c][0][l], lanes[c][1][l], lanes[c][2][l]) = (p.x, p.y, p.z);
            }
        }
        bytemuck::cast(lanes)
    }

    /// The mesh moved to world space: points by `M`, normals by `(M⁻¹)ᵀ`. In place when
    /// nothing else holds the positions (as after loading), else on a copy.
    pub fn transformed(mut self, t: &Transform) -> Mesh {
        if *t == Transform::IDENTITY {
            return self;
        }
        let positions = Arc::make_mut(&mut self.padded_positions);
        let n = positions.len() - 1;
        positions[..n].par_iter_mut().for_each(|p| *p = t.point(*p));
        self.bounds = bounds(&positions[..n]);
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
        self.bounds
    }
}
