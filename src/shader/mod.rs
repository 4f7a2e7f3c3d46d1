//! Shaders: what a surface does with the light that reaches it.
//!
//! Shaders never trace rays. The integrator ([`crate::render`]) finds the visible lights
//! and calls [`Shader::direct`] once per light with the irradiance `E = I/r²`; a shader
//! with a light-independent colour reports it through [`Shader::emitted`].
//!
//! Formulas use `n` the unit shading normal, `wo = −normalize(ray.dir)` towards the
//! viewer and `wi` the unit direction towards the light (spec §5). There is no ambient
//! term and no 1/π.

mod lambertian;
mod phong;

pub use lambertian::Lambertian;
pub use phong::Phong;

use crate::math::{Rgb, Vec3};

/// Index of a shader in [`crate::scene::Scene::shaders`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ShaderId(pub u32);

/// The closed set of shader types the scene format knows (`<shader type="…">`).
#[derive(Clone, Debug, PartialEq)]
pub enum Shader {
    Lambertian(Lambertian),
    Phong(Phong),
    /// `<shader type="RGBNormals"/>`: colour `(n + 1)/2`, independent of the lights.
    RgbNormals,
}

impl Shader {
    /// The scene format's `type=` names, for error messages.
    pub const TYPES: &'static [&'static str] = &["Lambertian", "Phong", "RGBNormals"];

    /// Whether the shader responds to lights (so shadow rays are worth tracing).
    pub fn uses_lights(&self) -> bool {
        !matches!(self, Shader::RgbNormals)
    }

    /// Light towards `wo` due to one light from `wi` with irradiance `e = I/r²`; the caller
    /// has checked that `n·wi > 0` and that the light is visible.
    pub fn direct(&self, n: Vec3, wo: Vec3, wi: Vec3, e: Rgb) -> Rgb {
        match self {
            Shader::Lambertian(s) => s.direct(n, wi, e),
            Shader::Phong(s) => s.direct(n, wo, wi, e),
            Shader::RgbNormals => Rgb::BLACK,
        }
    }

    /// Light-independent colour at a point with shading normal `n`.
    pub fn emitted(&self, n: Vec3) -> Rgb {
        match self {
            Shader::RgbNormals => Rgb::new(n.x + 1.0, n.y + 1.0, n.z + 1.0) * 0.5,
            _ => Rgb::BLACK,
        }
    }
}
