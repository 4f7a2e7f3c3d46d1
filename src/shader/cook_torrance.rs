//! Cook–Torrance microfacet reflection with a Beckmann distribution and the Fresnel term
//! from the refractive index.
//!
//! ```xml
//! <shader type="CookTorrance">
//!   <diffuseColor>.7 .2 .1</diffuseColor><specularColor>1 1 1</specularColor>
//!   <roughness>0.3</roughness><refractiveIndex>1.5</refractiveIndex>
//! </shader>
//! ```

use super::fresnel::fresnel;
use crate::math::{Rgb, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct CookTorrance {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub roughness: f32,
    pub ior: f32,
}

impl CookTorrance {
    /// With `h = normalize(l + v)`, `m` the roughness (docs/scene-format.md §5):
    /// `F = fresnel(n, v, η)` (uses n·v), `D = exp((nh² − 1)/(m²nh²)) / (m²nh⁴)` (no π),
    /// `G = min(1, 2·nh·nv/vh, 2·nh·nl/vh)`, `spec = F·D·G / (π·nv·nl)` — the same as
    /// `F·``beckmann``·G/(nv·nl)` —, 0 where `nv`, `nh` or `vh` is not positive;
    /// `L = (kd·nl + ks·spec)·E` — like Phong, the specular term is not multiplied by nl.
    pub fn direct(&self, kd: Rgb, n: Vec3, v: Vec3, l: Vec3, e: Rgb) -> Rgb {
        let h = (l + v).normalize_or_zero();
        let (nh, nv, nl, vh) = (n.dot(h), n.dot(v), n.dot(l), v.dot(h));
        let spec = if nv > 0.0 && nh > 0.0 && vh > 0.0 {
            fresnel(n, v, self.ior) * beckmann(nh, self.roughness) * shadowing(nh, nv, nl, vh) / (nv * nl)
        } else {
            0.0
        };
        (kd * nl + self.specular * spec) * e
    }
}

/// The normalized Beckmann distribution of roughness `m` at `nh = cos θh`:
/// `D = exp((nh² − 1)/(m²·nh²)) / (π·m²·nh⁴)` (`(nh² − 1)/nh² = −tan²θh`).
pub fn beckmann(nh: f32, m: f32) -> f32 {
    let (m2, nh2) = (m * m, nh * nh);
    ((nh2 - 1.0) / (m2 * nh2)).exp() / (std::f32::consts::PI * m2 * nh2 * nh2)
}

/// Cook–Torrance's shadowing and masking term `G = min(1, 2·nh·nv/vh, 2·nh·nl/vh)`.
pub fn shadowing(nh: f32, nv: f32, nl: f32, vh: f32) -> f32 {
    (2.0 * nh * nv / vh).min(2.0 * nh * nl / vh).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The spec's configuration: hit (0,0,1) on a unit sphere, eye (0,0,2), light (1,1,3).
    fn shade(kd: Rgb, roughness: f32) -> Rgb {
        let s = CookTorrance { diffuse: kd, specular: Rgb::WHITE, roughness, ior: 2.0 };
        let p = Vec3::Z;
        let to_light = Vec3::new(1.0, 1.0, 3.0) - p;
        let e = Rgb::WHITE * (1.0 / to_light.length_squared());
        s.direct(kd, Vec3::Z, Vec3::Z, to_light.normalize(), e)
    }

    #[test]
    fn spec_test_values() {
        let c = shade(Rgb::WHITE, 1.0);
        for v in c.to_array() {
            assert_relative_eq!(v, 0.14399356, epsilon = 1e-6);
        }
        let c = shade(Rgb::new(0.7, 0.2, 0.1), 1.0);
        assert_relative_eq!(c.r, 0.10316873, epsilon = 1e-6);
        assert_relative_eq!(c.g, 0.03512735, epsilon = 1e-6);
        assert_relative_eq!(c.b, 0.02151907, epsilon = 1e-6);
        let c = shade(Rgb::new(0.7, 0.2, 0.1), 5.0);
        assert_relative_eq!(c.r, 0.0956066, epsilon = 1e-6);
        assert_relative_eq!(c.g, 0.02756521, epsilon = 1e-6);
        assert_relative_eq!(c.b, 0.013956933, epsilon = 1e-6);
    }
}
