//! Blinn–Phong reflection.
//!
//! ```xml
//! <shader name="blue" type="Phong">
//!   <diffuseColor>.2 .3 .8</diffuseColor><specularColor>1 1 0</specularColor>
//!   <exponent>50</exponent>
//! </shader>
//! ```

use crate::math::{Rgb, Vec3};

/// `h = normalize(l + v)`, `L = (kd·(n·l) + ks·max(0, n·h)^p) · E` — the specular term is
/// not multiplied by `n·l`, as in the original framework. `kd` is `diffuse` or the
/// texture's colour at the hit.
#[derive(Clone, Debug, PartialEq)]
pub struct Phong {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub exponent: f32,
}

impl Phong {
    pub fn direct(&self, kd: Rgb, n: Vec3, wo: Vec3, wi: Vec3, e: Rgb) -> Rgb {
        let h = (wi + wo).normalize_or_zero();
        let spec = power(n.dot(h).max(0.0), self.exponent);
        (kd * n.dot(wi) + self.specular * spec) * e
    }
}

/// `x^p`: by repeated squaring (`powi`) when `p` is a whole number below 2¹⁶, as Phong
/// exponents nearly always are (several times faster than `powf`, equal to a few ulps);
/// `powf` otherwise.
fn power(x: f32, p: f32) -> f32 {
    if p.fract() == 0.0 && p.abs() < 65536.0 {
        x.powi(p as i32)
    } else {
        x.powf(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn mirror_configuration_gives_full_highlight() {
        let s = Phong { diffuse: Rgb::new(0.2, 0.3, 0.8), specular: Rgb::new(1.0, 1.0, 0.0), exponent: 50.0 };
        let w = Vec3::new(1.0, 1.0, 0.0).normalize();
        let wo = Vec3::new(-1.0, 1.0, 0.0).normalize();
        let l = s.direct(s.diffuse, Vec3::Y, wo, w, Rgb::WHITE);
        let c = std::f32::consts::FRAC_1_SQRT_2;
        assert_relative_eq!(l.r, 0.2 * c + 1.0, epsilon = 1e-5);
        assert_relative_eq!(l.b, 0.8 * c, epsilon = 1e-5);
    }

    #[test]
    fn powers_match_independent_formulas() {
        for x in [0.0f32, 1e-3, 0.3, 0.5, 0.9, 0.999, 1.0] {
            for p in [1.0f32, 2.0, 7.0, 50.0, 60.0, 1000.0] {
                assert_relative_eq!(power(x, p), x.powf(p), max_relative = 1e-5);
            }
            // A fractional exponent, against an independent formula: x^2.5 = x²·√x.
            assert_relative_eq!(power(x, 2.5), x * x * x.sqrt(), max_relative = 1e-6);
        }
    }

    #[test]
    fn highlight_falls_with_exponent() {
        let s = Phong { diffuse: Rgb::BLACK, specular: Rgb::WHITE, exponent: 10.0 };
        // wo = wi tilted 60° from n: h = wi, n·h = 0.5.
        let wi = Vec3::new(3f32.sqrt() / 2.0, 0.5, 0.0);
        let l = s.direct(s.diffuse, Vec3::Y, wi, wi, Rgb::WHITE);
        assert_relative_eq!(l.g, 0.5f32.powi(10), epsilon = 1e-7);
    }
}
