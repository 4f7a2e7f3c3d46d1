//! Lambertian diffuse reflection.
//!
//! ```xml
//! <shader name="gray" type="Lambertian"><diffuseColor>.5 .5 .5</diffuseColor></shader>
//! ```

use crate::math::{Rgb, Vec3};

/// `L = kd · E · (n·l)` per light — the course's convention, without 1/π. `kd` is
/// `diffuse` or the texture's colour at the hit.
#[derive(Clone, Debug, PartialEq)]
pub struct Lambertian {
    pub diffuse: Rgb,
}

impl Lambertian {
    pub fn direct(&self, kd: Rgb, n: Vec3, wi: Vec3, e: Rgb) -> Rgb {
        kd * e * n.dot(wi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cosine_falloff_without_pi() {
        let s = Lambertian { diffuse: Rgb::new(0.5, 1.0, 0.25) };
        let wi = Vec3::new(1.0, 1.0, 0.0).normalize();
        let l = s.direct(s.diffuse, Vec3::Y, wi, Rgb::new(2.0, 2.0, 2.0));
        assert_relative_eq!(l.r, 0.5 * 2.0 * std::f32::consts::FRAC_1_SQRT_2, epsilon = 1e-6);
        assert_relative_eq!(l.g, 2.0 * std::f32::consts::FRAC_1_SQRT_2, epsilon = 1e-6);
    }
}
