//! Math types: glam re-exports, the [`Rgb`] colour, and reflection about a normal.
//!
//! Geometry is single precision (`Vec3`, `Affine3A`): Embree works in `f32`, and the
//! in-house code uses the same numbers so both see the same scene.

pub use glam::{Affine3A, BVec4A, Mat3, Mat3A, Mat4, Vec2, Vec3, Vec3A, Vec4};

/// A linear RGB colour or radiance. Kept apart from `Vec3` so points and colours never mix.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rgb {
    pub r: f32,
    pub g: f32,
    pub b: f32,
}

impl Rgb {
    pub const BLACK: Rgb = Rgb::new(0.0, 0.0, 0.0);
    pub const WHITE: Rgb = Rgb::new(1.0, 1.0, 1.0);

    pub const fn splat(v: f32) -> Rgb {
        Rgb::new(v, v, v)
    }

    pub const fn new(r: f32, g: f32, b: f32) -> Rgb {
        Rgb { r, g, b }
    }

    pub fn from_array([r, g, b]: [f32; 3]) -> Rgb {
        Rgb { r, g, b }
    }

    pub fn to_array(self) -> [f32; 3] {
        [self.r, self.g, self.b]
    }

    /// Applies `f` to each channel.
    pub fn map(self, f: impl Fn(f32) -> f32) -> Rgb {
        Rgb::new(f(self.r), f(self.g), f(self.b))
    }

    pub fn is_black(self) -> bool {
        self.r == 0.0 && self.g == 0.0 && self.b == 0.0
    }

    pub fn is_finite(self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite()
    }

    /// The largest channel.
    pub fn max_channel(self) -> f32 {
        self.r.max(self.g).max(self.b)
    }
}

impl std::ops::Add for Rgb {
    type Output = Rgb;
    fn add(self, o: Rgb) -> Rgb {
        Rgb::new(self.r + o.r, self.g + o.g, self.b + o.b)
    }
}

impl std::ops::AddAssign for Rgb {
    fn add_assign(&mut self, o: Rgb) {
        *self = *self + o;
    }
}

impl std::ops::Mul for Rgb {
    type Output = Rgb;
    fn mul(self, o: Rgb) -> Rgb {
        Rgb::new(self.r * o.r, self.g * o.g, self.b * o.b)
    }
}

impl std::ops::Mul<f32> for Rgb {
    type Output = Rgb;
    fn mul(self, s: f32) -> Rgb {
        self.map(|c| c * s)
    }
}

/// Mirror reflection of `wo` (pointing away from the surface) about `n`: `2(n·wo)n − wo`.
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(wo) * n - wo
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn reflection_keeps_the_angle() {
        let n = Vec3::Y;
        let wo = Vec3::new(1.0, 1.0, 0.0).normalize();
        let r = reflect(wo, n);
        assert_relative_eq!(r.x, -wo.x);
        assert_relative_eq!(r.y, wo.y);
    }

    #[test]
    fn colours_multiply_per_channel() {
        let c = Rgb::new(0.5, 1.0, 2.0) * Rgb::new(2.0, 3.0, 0.5) * 2.0;
        assert_eq!(c, Rgb::new(2.0, 6.0, 2.0));
    }
}
