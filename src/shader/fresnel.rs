//! The Fresnel reflectance of a dielectric interface: the full unpolarized formula, not
//! Schlick's approximation (docs/scene-format.md §5).

use crate::math::Vec3;

/// Reflectance seen along `v` (pointing away from the surface) at an interface with
/// normal `n` and relative index `eta` (the side `n` points into over the other). Like
/// the original, it uses `c = n·v` as given: callers pass unit vectors (the test
/// values with unnormalized vectors check exactly this).
///
/// ```text
/// c = n·v;  c < 0 → 0
/// c2² = 1 − (1 − c²)/η²;  c2² < 0 → 1        (total internal reflection)
/// Fp = (ηc − c2)/(ηc + c2),  Fs = (c − ηc2)/(c + ηc2),  F = (Fp² + Fs²)/2
/// ```
/// An `eta` of 0 (a Glazed shader without an index) gives 1: a perfect mirror.
pub fn fresnel(n: Vec3, v: Vec3, eta: f32) -> f32 {
    fresnel_of_cos(n.dot(v), eta)
}

/// [`fresnel`] for `c = n·v` given: the same formula (for the 2018 microfacet lobe, whose
/// factor is of `|l·h|`, and for which the form `g² = η² − 1 + c²` of Walter et al. 2007
/// is this one with `g = η·c2`).
pub fn fresnel_of_cos(c: f32, eta: f32) -> f32 {
    if c < 0.0 {
        return 0.0;
    }
    let c2sq = 1.0 - (1.0 - c * c) / (eta * eta);
    if c2sq < 0.0 || !c2sq.is_finite() {
        return 1.0;
    }
    let c2 = c2sq.sqrt();
    let fp = (eta * c - c2) / (eta * c + c2);
    let fs = (c - eta * c2) / (c + eta * c2);
    (fp * fp + fs * fs) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn spec_test_values() {
        assert_relative_eq!(fresnel(Vec3::ONE, Vec3::ONE, 2.0), 0.1549192, epsilon = 1e-6);
        let (n, v) = (Vec3::new(1.0, 2.0, 0.0), Vec3::new(-1.0, 1.0, 0.0));
        assert_relative_eq!(fresnel(n, v, 2.0), 1.0 / 9.0, epsilon = 1e-6);
        assert_relative_eq!(fresnel(n, v, 5.0), 4.0 / 9.0, epsilon = 1e-6);
    }

    #[test]
    fn limits() {
        for eta in [1.33f32, 1.5, 2.4] {
            // Normal incidence: ((η − 1)/(η + 1))².
            let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
            assert_relative_eq!(fresnel(Vec3::Z, Vec3::Z, eta), r0, epsilon = 1e-6);
            // Grazing incidence → 1.
            let grazing = Vec3::new(1.0, 0.0, 1e-4).normalize();
            assert!(fresnel(Vec3::Z, grazing, eta) > 0.99);
            // From the dense side beyond the critical angle: total internal reflection.
            let steep = Vec3::new(1.0, 0.0, 0.3).normalize();
            assert_eq!(fresnel(Vec3::Z, steep, 1.0 / eta), 1.0);
        }
        assert_eq!(fresnel(Vec3::Z, Vec3::Z, 0.0), 1.0);
        assert_eq!(fresnel(Vec3::Z, -Vec3::Z, 1.5), 0.0);
    }
}
