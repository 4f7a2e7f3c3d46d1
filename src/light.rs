//! Lights (spec §4). Every light has an `intensity` colour (default 1 1 1); there is no
//! ambient term.
//!
//! ```xml
//! <light type="PointLight"><position>3 10 5</position><intensity>9 9 9</intensity></light>
//! <light type="DirectionalLight"><direction>1 1 1</direction></light>
//! ```
//! A Ray 1 `<light>` without `type` is a point light.

use crate::math::{Rgb, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Irradiance `I/r²`; its shadow ray ends at the light.
    Point { position: Vec3, intensity: Rgb },
    /// `direction` points towards the light; no falloff; the shadow ray is unbounded.
    Directional { direction: Vec3, intensity: Rgb },
}

/// What a surface point sees of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the point towards the light.
    pub wi: Vec3,
    /// Distance to the light along `wi` (∞ for a directional light).
    pub distance: f32,
    /// `I/r²` (point) or `I` (directional).
    pub irradiance: Rgb,
}

impl Light {
    /// The light as seen from `p`.
    pub fn sample(&self, p: Vec3) -> LightSample {
        match *self {
            Light::Point { position, intensity } => {
                let d = position - p;
                let r2 = d.length_squared();
                let r = r2.sqrt();
                LightSample { wi: d / r, distance: r, irradiance: intensity * (1.0 / r2) }
            }
            Light::Directional { direction, intensity } => {
                LightSample { wi: direction.normalize(), distance: f32::INFINITY, irradiance: intensity }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn point_light_falls_off_with_square_distance() {
        let l = Light::Point { position: Vec3::new(0.0, 2.0, 0.0), intensity: Rgb::new(8.0, 4.0, 0.0) };
        let s = l.sample(Vec3::ZERO);
        assert_eq!(s.wi, Vec3::Y);
        assert_relative_eq!(s.distance, 2.0);
        assert_eq!(s.irradiance, Rgb::new(2.0, 1.0, 0.0));
    }

    #[test]
    fn directional_light_has_no_falloff() {
        let l = Light::Directional { direction: Vec3::new(0.0, 3.0, 0.0), intensity: Rgb::WHITE };
        let s = l.sample(Vec3::splat(100.0));
        assert_eq!(s.wi, Vec3::Y);
        assert!(s.distance.is_infinite());
        assert_eq!(s.irradiance, Rgb::WHITE);
    }
}
