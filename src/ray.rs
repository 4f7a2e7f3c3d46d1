//! Rays and the hits an accelerator reports.

use crate::math::Vec3;

/// The smallest parameter at which any ray may hit (docs/scene-format.md §7: every ray
/// starts at 1e-6).
pub const T_MIN: f32 = 1e-6;

/// A ray `origin + t·dir` for `t` in `[t_min, t_max]`. `dir` need not be normalized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_min: f32,
    pub t_max: f32,
}

impl Ray {
    /// An unbounded ray from `origin` (`t ≥ T_MIN`).
    pub fn new(origin: Vec3, dir: Vec3) -> Ray {
        Ray { origin, dir, t_min: T_MIN, t_max: f32::INFINITY }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// The closest intersection: which geometry and primitive, at which `t`, with the
/// primitive's own parameters `uv` (barycentrics for triangles, unused for quadrics) and,
/// for a triangle, its unnormalized geometric normal `ng = (p1 − p0) × (p2 − p0)` in the
/// mesh's own space (object space inside an instance; zero for quadrics, whose normal
/// follows from the hit point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub geom: u32,
    pub prim: u32,
    pub uv: [f32; 2],
    pub ng: Vec3,
}
