//! The ray–triangle test (Möller–Trumbore).

use crate::math::Vec3;
use crate::ray::Ray;

/// Intersects `ray` with triangle `(p0, p1, p2)`. Returns `(t, u, v)` with the hit at
/// `(1 − u − v)·p0 + u·p1 + v·p2` — Embree's barycentric convention — when
/// `t_min ≤ t ≤ t_max`. Solves `o + t·d = p0 + u·e1 + v·e2` by Cramer's rule:
/// `P = d × e2`, `det = e1·P`, `u = (o − p0)·P / det`, `Q = (o − p0) × e1`,
/// `v = d·Q / det`, `t = e2·Q / det`.
pub fn intersect_triangle(ray: &Ray, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pvec = ray.dir.cross(e2);
    let det = e1.dot(pvec);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - p0;
    let u = s.dot(pvec) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= ray.t_min && t <= ray.t_max).then_some((t, u, v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn tri() -> (Vec3, Vec3, Vec3) {
        (Vec3::ZERO, Vec3::X, Vec3::Y)
    }

    #[test]
    fn hits_inside_with_barycentrics() {
        let (a, b, c) = tri();
        let ray = Ray::new(Vec3::new(0.25, 0.5, 2.0), -Vec3::Z);
        let (t, u, v) = intersect_triangle(&ray, a, b, c).unwrap();
        assert_relative_eq!(t, 2.0);
        assert_relative_eq!(u, 0.25);
        assert_relative_eq!(v, 0.5);
    }

    #[test]
    fn misses_outside_and_behind_and_beyond() {
        let (a, b, c) = tri();
        assert!(
            intersect_triangle(&Ray::new(Vec3::new(0.8, 0.8, 1.0), -Vec3::Z), a, b, c).is_none()
        );
        assert!(
            intersect_triangle(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::Z), a, b, c).is_none()
        );
        let mut short = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
        short.t_max = 0.5;
        assert!(intersect_triangle(&short, a, b, c).is_none());
    }

    #[test]
    fn parallel_ray_misses() {
        let (a, b, c) = tri();
        assert!(
            intersect_triangle(&Ray::new(Vec3::new(0.2, 0.2, 0.0), Vec3::X), a, b, c).is_none()
        );
    }
}
