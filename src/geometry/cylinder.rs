//! Capped cylinders along object z, intersected in object space.
//!
//! ```xml
//! <surface type="Cylinder"><center>0 0 0</center><radius>1</radius><height>5</height></surface>
//! ```

use super::{Aabb, Transform};
use crate::math::Vec3;
use crate::ray::Ray;

/// The solid `(x − cx)² + (y − cy)² ≤ r²`, `|z − cz| ≤ h/2` in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    pub center: Vec3,
    pub radius: f32,
    pub height: f32,
    pub transform: Transform,
}

impl Cylinder {
    /// The nearest hit with the side or a cap in `[t_min, t_max]`, in `f64`.
    ///
    /// In object space (`o' = M⁻¹o − c`, `d' = M⁻¹d`): the side solves
    /// `(o'x + t·d'x)² + (o'y + t·d'y)² = r²` with `|o'z + t·d'z| ≤ h/2`; the caps are the
    /// planes `z = ±h/2` hit within radius `r`.
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let o = (self.transform.object_from_world.transform_point3(ray.origin) - self.center).as_dvec3();
        let d = self.transform.object_from_world.transform_vector3(ray.dir).as_dvec3();
        let (r, half) = (f64::from(self.radius), f64::from(self.height) / 2.0);
        let (lo, hi) = (f64::from(ray.t_min), f64::from(ray.t_max));
        let mut best: Option<f64> = None;
        let mut consider = |t: f64, ok: bool| {
            if ok && t >= lo && t <= hi && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        };
        let a = d.x * d.x + d.y * d.y;
        if a > 0.0 {
            let b = o.x * d.x + o.y * d.y;
            let c = o.x * o.x + o.y * o.y - r * r;
            let disc = b * b - a * c;
            if disc >= 0.0 {
                let q = -(b + disc.sqrt().copysign(b));
                for t in [q / a, if q != 0.0 { c / q } else { f64::NAN }] {
                    consider(t, (o.z + t * d.z).abs() <= half);
                }
            }
        }
        if d.z != 0.0 {
            for z in [-half, half] {
                let t = (z - o.z) / d.z;
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                consider(t, x * x + y * y <= r * r);
            }
        }
        best.map(|t| t as f32)
    }

    /// World-space bounds: the object box `c ± (r, r, h/2)` through the transform.
    pub fn bounds(&self) -> Aabb {
        let e = Vec3::new(self.radius, self.radius, self.height / 2.0);
        Aabb::new(self.center - e, self.center + e).transformed(&self.transform.world_from_object)
    }

    /// The world-space unit normal at world point `p`: radial on the side, ±z on a cap,
    /// whichever surface `p` lies closer to.
    pub fn normal(&self, p: Vec3) -> Vec3 {
        let q = self.transform.object_from_world.transform_point3(p) - self.center;
        let radial = q.x.hypot(q.y);
        let to_side = (radial - self.radius).abs();
        let to_cap = (q.z.abs() - self.height / 2.0).abs();
        let n = if to_cap < to_side || radial == 0.0 {
            Vec3::Z * q.z.signum()
        } else {
            Vec3::new(q.x, q.y, 0.0) / radial
        };
        self.transform.normal(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn cyl() -> Cylinder {
        Cylinder { center: Vec3::ZERO, radius: 1.0, height: 4.0, transform: Transform::IDENTITY }
    }

    #[test]
    fn hits_side_and_caps() {
        let c = cyl();
        let side = Ray::new(Vec3::new(5.0, 0.0, 1.0), -Vec3::X);
        assert_relative_eq!(c.intersect(&side).unwrap(), 4.0, epsilon = 1e-6);
        assert_relative_eq!(c.normal(side.at(4.0)).x, 1.0, epsilon = 1e-6);
        let top = Ray::new(Vec3::new(0.5, 0.0, 10.0), -Vec3::Z);
        assert_relative_eq!(c.intersect(&top).unwrap(), 8.0, epsilon = 1e-6);
        assert_relative_eq!(c.normal(top.at(8.0)).z, 1.0, epsilon = 1e-6);
        // Above the top along x: misses the finite side.
        assert!(c.intersect(&Ray::new(Vec3::new(5.0, 0.0, 3.0), -Vec3::X)).is_none());
        // Outside the radius along z: misses the caps.
        assert!(c.intersect(&Ray::new(Vec3::new(1.5, 0.0, 10.0), -Vec3::Z)).is_none());
        // From inside: the far cap.
        assert_relative_eq!(c.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).unwrap(), 2.0, epsilon = 1e-6);
    }

    #[test]
    fn transformed_cylinder_lies_along_x() {
        let mut c = cyl();
        c.transform = Transform::new(crate::math::Affine3A::from_rotation_y(std::f32::consts::FRAC_PI_2));
        let ray = Ray::new(Vec3::new(10.0, 0.0, 0.0), -Vec3::X);
        assert_relative_eq!(c.intersect(&ray).unwrap(), 8.0, epsilon = 1e-5);
        let b = c.bounds();
        assert_relative_eq!(b.max.x, 2.0, epsilon = 1e-5);
        assert_relative_eq!(b.max.z, 1.0, epsilon = 1e-5);
    }
}
