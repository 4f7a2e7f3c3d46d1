//! Lights (docs/scene-format.md §4; ray2's area and spot lights: README, Extensions).
//! Every light has an `intensity` colour (default 1 1 1); there is no ambient term.
//!
//! ```xml
//! <light type="PointLight"><position>3 10 5</position><intensity>9 9 9</intensity></light>
//! <light type="DirectionalLight"><direction>1 1 1</direction></light>
//! <light type="SpotLight">
//!   <position>0 4 0</position><direction>0 -1 0</direction><intensity>20 20 20</intensity>
//!   <beamAngle>0.09</beamAngle><falloffAngle>0.12</falloffAngle>   <!-- radians -->
//! </light>
//! <light type="RectangleLight">
//!   <position>0 3 0</position><normalDir>0 -1 0</normalDir><upDir>0 0 1</upDir>
//!   <width>1</width><height>0.5</height><intensity>10 10 10</intensity>
//! </light>
//! ```
//! A Ray 1 `<light>` without `type` is a point light. A RectangleLight needs `normalDir`;
//! its `upDir` defaults to +y (+z when it faces up or down), `width` and `height` to 1.
//! A SpotLight's `beamAngle` defaults to π/4 and `falloffAngle` to 0 (a hard edge).

use crate::math::{Rgb, Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Irradiance `I/r²`; its shadow ray ends at the light.
    Point { position: Vec3, intensity: Rgb },
    /// `direction` points towards the light; no falloff; the shadow ray is unbounded.
    Directional { direction: Vec3, intensity: Rgb },
    /// A point light that shines around the unit `direction`: see [`spot_factor`].
    Spot { position: Vec3, direction: Vec3, intensity: Rgb, beam: f32, falloff: f32 },
    /// A rectangle centred at `centre`, spanned by `half_u` and `half_v` (half its width
    /// and height along `u = normalize(upDir × w)` and `v = w × u`), emitting towards its
    /// unit normal `w = normalize(normalDir)`.
    Rectangle { centre: Vec3, half_u: Vec3, half_v: Vec3, normal: Vec3, intensity: Rgb },
}

/// What a surface point sees of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the point towards the light.
    pub wi: Vec3,
    /// Distance to the light along `wi` (∞ for a directional light).
    pub distance: f32,
    /// `I/r²` (point) or `I` (directional); see the variants for the others.
    pub irradiance: Rgb,
    /// For an area light, the density per steradian its point was drawn with,
    /// `r²/(A·cos θ_l)` (`+∞` edge-on); `None` for a light that is a point or a direction.
    pub pdf: Option<f32>,
}

/// The spotlight's share of its intensity at angle `θ` from its direction: 1 within the
/// `beam`, 0 beyond `beam + falloff`, and between them the smoothstep `s²(3 − 2s)` of
/// `s = (beam + falloff − θ)/falloff`, which is C¹: its slope is 0 at both ends (and
/// `−1.5/falloff` at the middle).
pub fn spot_factor(theta: f32, beam: f32, falloff: f32) -> f32 {
    if theta <= beam {
        1.0
    } else if theta >= beam + falloff {
        0.0
    } else {
        let s = (beam + falloff - theta) / falloff;
        s * s * (3.0 - 2.0 * s)
    }
}

/// Irradiance `I/r²` from a point at offset `d`, with its direction and distance.
fn point(d: Vec3, intensity: Rgb) -> LightSample {
    let r2 = d.length_squared();
    let r = r2.sqrt();
    LightSample { wi: d / r, distance: r, irradiance: intensity * (1.0 / r2), pdf: None }
}

impl Light {
    /// Whether the light has an area (then [`Light::sample`] uses its `u`).
    pub fn is_area(&self) -> bool {
        matches!(self, Light::Rectangle { .. })
    }

    /// The light as seen from `p`. `u ∈ [0, 1)²` picks the point on an area light:
    /// `q = centre + (2u₀ − 1)·half_u + (2u₁ − 1)·half_v`, with irradiance
    /// `I·max(0, −w·wi)·A/r²` (`A` the area: one uniform sample's estimate, 1/pdf = A).
    pub fn sample(&self, p: Vec3, u: Vec2) -> LightSample {
        match *self {
            Light::Point { position, intensity } => point(position - p, intensity),
            Light::Directional { direction, intensity } => {
                let wi = direction.normalize();
                LightSample { wi, distance: f32::INFINITY, irradiance: intensity, pdf: None }
            }
            Light::Spot { position, direction, intensity, beam, falloff } => {
                let s = point(position - p, intensity);
                let theta = (-s.wi).dot(direction).clamp(-1.0, 1.0).acos();
                LightSample { irradiance: s.irradiance * spot_factor(theta, beam, falloff), ..s }
            }
            Light::Rectangle { centre, half_u, half_v, normal, intensity } => {
                let q = centre + half_u * (2.0 * u.x - 1.0) + half_v * (2.0 * u.y - 1.0);
                let s = point(q - p, intensity);
                let area = 4.0 * half_u.length() * half_v.length();
                let cos_light = (-s.wi).dot(normal).max(0.0);
                let pdf = Some(s.distance * s.distance / (area * cos_light));
                LightSample { irradiance: s.irradiance * (cos_light * area), pdf, ..s }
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
        let s = l.sample(Vec3::ZERO, Vec2::ZERO);
        assert_eq!(s.wi, Vec3::Y);
        assert_relative_eq!(s.distance, 2.0);
        assert_eq!(s.irradiance, Rgb::new(2.0, 1.0, 0.0));
    }

    #[test]
    fn directional_light_has_no_falloff() {
        let l = Light::Directional { direction: Vec3::new(0.0, 3.0, 0.0), intensity: Rgb::WHITE };
        let s = l.sample(Vec3::splat(100.0), Vec2::ZERO);
        assert_eq!(s.wi, Vec3::Y);
        assert!(s.distance.is_infinite());
        assert_eq!(s.irradiance, Rgb::WHITE);
    }

    #[test]
    fn spotlight_is_full_in_the_beam_dark_beyond_and_c1_between() {
        let (beam, falloff) = (0.09, 0.12);
        assert_eq!(spot_factor(0.0, beam, falloff), 1.0);
        assert_eq!(spot_factor(beam, beam, falloff), 1.0);
        assert_eq!(spot_factor(beam + falloff, beam, falloff), 0.0);
        assert_eq!(spot_factor(1.0, beam, falloff), 0.0);
        assert!((spot_factor(beam + falloff / 2.0, beam, falloff) - 0.5).abs() < 1e-6);
        // The one-sided difference quotients at both ends shrink in proportion to h (they
        // are 3h/falloff² to first order): the slope is 0 there, as it is outside (C¹).
        for h in [1e-2f32, 1e-3] {
            let bound = 3.5 * h / (falloff * falloff);
            assert!((1.0 - spot_factor(beam + h, beam, falloff)) / h < bound, "h = {h}");
            assert!(spot_factor(beam + falloff - h, beam, falloff) / h < bound, "h = {h}");
        }
        let h = 1e-3f32;
        let mid = beam + falloff / 2.0;
        let slope = (spot_factor(mid + h, beam, falloff) - spot_factor(mid - h, beam, falloff)) / (2.0 * h);
        assert!((slope + 1.5 / falloff).abs() < 0.01);
        // And monotone between.
        let f: Vec<f32> =
            (0..=100).map(|i| spot_factor(beam + falloff * i as f32 / 100.0, beam, falloff)).collect();
        assert!(f.windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn spotlight_is_a_point_light_times_its_factor() {
        let spot = Light::Spot {
            position: Vec3::new(0.0, 2.0, 0.0),
            direction: -Vec3::Y,
            intensity: Rgb::new(8.0, 8.0, 8.0),
            beam: 0.3,
            falloff: 0.2,
        };
        assert_eq!(spot.sample(Vec3::ZERO, Vec2::ZERO).irradiance, Rgb::new(2.0, 2.0, 2.0));
        // 0.4 rad off the axis: halfway through the falloff.
        let p = Vec3::new(2.0 * 0.4f32.tan(), 0.0, 0.0);
        let s = spot.sample(p, Vec2::ZERO);
        assert_relative_eq!(
            s.irradiance.r,
            8.0 / p.distance_squared(Vec3::new(0.0, 2.0, 0.0)) * 0.5,
            epsilon = 1e-5
        );
        assert_eq!(spot.sample(Vec3::new(5.0, 0.0, 0.0), Vec2::ZERO).irradiance, Rgb::BLACK);
    }

    /// `∫ cos θ_p cos θ_l / r² dA` over a `a×b` rectangle parallel to the receiving
    /// plane at height `h`, above the point at one of its corners: π times the
    /// point-to-rectangle form factor (Howell's catalogue, C-11).
    fn corner_integral(a: f64, b: f64, h: f64) -> f64 {
        let (x, y) = (a / h, b / h);
        let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
        0.5 * (x / sx * (y / sx).atan() + y / sy * (x / sy).atan())
    }

    #[test]
    fn rectangle_light_converges_to_the_closed_form_irradiance() {
        // A 2×1 light 1.5 above the origin, facing down, seen by an upward-facing point
        // under it at (0.3, 0, 0.2): the sum of four corner rectangles.
        let light = Light::Rectangle {
            centre: Vec3::new(0.0, 1.5, 0.0),
            half_u: Vec3::new(1.0, 0.0, 0.0),
            half_v: Vec3::new(0.0, 0.0, 0.5),
            normal: -Vec3::Y,
            intensity: Rgb::WHITE,
        };
        let p = Vec3::new(0.3, 0.0, 0.2);
        let exact: f64 = [(0.7, 0.3), (1.3, 0.3), (0.7, 0.7), (1.3, 0.7)]
            .iter()
            .map(|&(a, b)| corner_integral(a, b, 1.5))
            .sum();
        // The estimator a Lambertian surface forms: (n·wi)·E per sample, uniform points.
        // One eye sample per pixel: each sample's own pixel, so its points are independent.
        let strata = crate::sampler::Strata::new(1, 1);
        let n = 200_000;
        let values: Vec<f64> = (0..n)
            .map(|x| {
                let mut s = crate::sampler::Sampler::new(0, x, 2, strata);
                s.start(0);
                let l = light.sample(p, s.next_2d());
                f64::from(Vec3::Y.dot(l.wi) * l.irradiance.r)
            })
            .collect();
        let mean = values.iter().sum::<f64>() / f64::from(n);
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / f64::from(n - 1);
        let sigma = (var / f64::from(n)).sqrt();
        assert!((mean - exact).abs() < 4.0 * sigma, "mean {mean} vs exact {exact} (σ {sigma})");
        assert!(sigma < 0.01 * exact, "the test resolves 1 %");
    }

    #[test]
    fn rectangle_light_is_dark_behind() {
        let light = Light::Rectangle {
            centre: Vec3::ZERO,
            half_u: Vec3::X,
            half_v: Vec3::Z,
            normal: -Vec3::Y,
            intensity: Rgb::WHITE,
        };
        assert_eq!(light.sample(Vec3::Y, Vec2::splat(0.5)).irradiance, Rgb::BLACK);
        let below = light.sample(-Vec3::Y, Vec2::splat(0.5));
        assert_relative_eq!(below.irradiance.r, 4.0); // A = 4, cos = 1, r = 1
    }
}
