//! Spheres, intersected in object space.
//!
//! ```xml
//! <surface type="Sphere"><center>0 0 0</center><radius>1</radius><shader ref="s"/></surface>
//! ```

use super::{Aabb, Transform};
use crate::math::{Vec2, Vec3};
use crate::ray::Ray;

/// A sphere `|p − center| = radius` in object space, placed by `transform`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    pub transform: Transform,
}

impl Sphere {
    /// The ray parameter of the nearest hit in `[t_min, t_max]`.
    ///
    /// The world ray maps to object space as `o' = M⁻¹o`, `d' = M⁻¹d` (not renormalized,
    /// so `t` is the same in both spaces). With `f = o' − c`: `a = d'·d'`, `b = f·d'`,
    /// `c = f·f − r²`, `t = (−b ∓ √(b² − ac))/a`. Solved in `f64`, as the original did.
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let o = self.transform.object_from_world.transform_point3(ray.origin) - self.center;
        let d = self.transform.object_from_world.transform_vector3(ray.dir);
        let (o, d) = (o.as_dvec3(), d.as_dvec3());
        let a = d.dot(d);
        let b = o.dot(d);
        let c = o.dot(o) - f64::from(self.radius) * f64::from(self.radius);
        let disc = b * b - a * c;
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        let root = disc.sqrt();
        // Stable roots: q = −(b + sign(b)·√disc); t = q/a and c/q.
        let q = -(b + root.copysign(b));
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
        let (near, far) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        let (lo, hi) = (f64::from(ray.t_min), f64::from(ray.t_max));
        [near, far].into_iter().find(|t| *t >= lo && *t <= hi).map(|t| t as f32)
    }

    /// World-space bounds: the object box `c ± r` through the transform.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.center - self.radius, self.center + self.radius)
            .transformed(&self.transform.world_from_object)
    }

    /// The unit object-space normal at world point `p`.
    pub fn object_normal(&self, p: Vec3) -> Vec3 {
        (self.transform.object_from_world.transform_point3(p) - self.center).normalize_or_zero()
    }

    /// The world-space shading normal at world point `p`.
    pub fn normal(&self, p: Vec3) -> Vec3 {
        self.transform.normal(self.object_normal(p))
    }

    /// Texture coordinates from the object-space normal `n`:
    /// `u = (atan2(n.x, n.z) + π)/(2π)`, `v = (asin(n.y) + π/2)/π`, both in [0, 1].
    /// (The original wrote `− π/2`, putting v in [−1, 0]: the same texels under
    /// RepeatTexture, but a ClampTexture then showed only its bottom row. ray2 does the
    /// sane thing; no reference depends on it.)
    pub fn uv(n: Vec3) -> Vec2 {
        use std::f32::consts::PI;
        Vec2::new((n.x.atan2(n.z) + PI) / (2.0 * PI), (n.y.clamp(-1.0, 1.0).asin() + PI / 2.0) / PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Affine3A;
    use approx::assert_relative_eq;

    fn unit(transform: Transform) -> Sphere {
        Sphere { center: Vec3::ZERO, radius: 1.0, transform }
    }

    #[test]
    fn hits_front_then_back_from_inside() {
        let s = unit(Transform::IDENTITY);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        assert_relative_eq!(s.intersect(&ray).unwrap(), 4.0);
        let inside = Ray::new(Vec3::ZERO, Vec3::X);
        assert_relative_eq!(s.intersect(&inside).unwrap(), 1.0);
        assert!(s.intersect(&Ray::new(Vec3::new(0.0, 2.0, 5.0), -Vec3::Z)).is_none());
    }

    #[test]
    fn transform_scales_and_moves() {
        let m = Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0))
            * Affine3A::from_scale(Vec3::new(2.0, 1.0, 1.0));
        let s = unit(Transform::new(m));
        let ray = Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::X);
        assert_relative_eq!(s.intersect(&ray).unwrap(), 8.0, epsilon = 1e-5);
        // An ellipsoid's normal follows the inverse transpose.
        let n = s.normal(Vec3::new(10.0 + 2.0f32.sqrt(), 0.5f32.sqrt(), 0.0));
        assert_relative_eq!(n.x / n.y, 0.5, epsilon = 1e-5);
        let b = s.bounds();
        assert_relative_eq!(b.min.x, 8.0);
        assert_relative_eq!(b.max.x, 12.0);
    }

    #[test]
    fn respects_the_ray_interval() {
        let s = unit(Transform::IDENTITY);
        let mut ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        ray.t_max = 3.9;
        assert!(s.intersect(&ray).is_none());
        ray.t_max = f32::INFINITY;
        ray.t_min = 4.5;
        assert_relative_eq!(s.intersect(&ray).unwrap(), 6.0);
    }
}
