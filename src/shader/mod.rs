//! Shaders: what a surface does with the light that reaches it.
//!
//! Shaders never trace rays. The integrator ([`crate::render`]) finds the visible lights
//! and calls [`Shader::direct`] once per light with the irradiance `E = I/r²`; it asks
//! [`Shader::continuations`] for the mirror and refraction rays to trace with their
//! weights; a light-independent colour comes from [`Shader::emitted`].
//!
//! Formulas use `n` the unit shading normal, `v = wo = −normalize(ray.dir)` towards the
//! viewer and `l = wi` the unit direction towards the light (docs/scene-format.md §5). There is no
//! ambient term and no 1/π. Any shader may carry a `<texture>`, which replaces its
//! diffuse colour where the surface has texture coordinates.

mod bsdf;
mod cook_torrance;
mod fresnel;
mod glass;
mod glazed;
mod lambertian;
mod metal;
mod phong;

pub use bsdf::{Bsdf, Distribution, Microfacet};
pub use cook_torrance::CookTorrance;
pub use fresnel::{fresnel, fresnel_of_cos};
pub use glass::Glass;
pub use glazed::Glazed;
pub use lambertian::Lambertian;
pub use metal::Metal;
pub use phong::Phong;

use crate::math::{reflect, Rgb, Vec2, Vec3};
use crate::texture::{Texture, TextureId};

/// The most Glazed coats one shader may stack.
pub const MAX_COATS: usize = 16;

/// Index of a shader in [`crate::scene::Scene::shaders`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ShaderId(pub u32);

/// A ray a shader wants traced: its direction and the weight (per channel) of what it
/// brings back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Continuation {
    pub dir: Vec3,
    pub weight: Rgb,
    /// How `dir` was drawn: what the integrator weighs the light it finds against.
    pub drawn: Drawn,
    /// Whether the ray brings back only what its hit emits (or the environment where it
    /// misses): a direction a 2018 BSDF drew under BSDF sampling or MIS, which does not
    /// recurse.
    pub emission_only: bool,
}

/// How a continuation's direction was drawn, with its density per steradian where the
/// light it finds is shared, by multiple importance sampling, with the strategies that
/// sample lights and the environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drawn {
    /// Fixed (a mirror or refraction ray) or drawn with nothing to share (BSDF sampling).
    Alone,
    /// From a glossy lobe of the 2015 model: the environment it finds weighed by the
    /// power heuristic against the environment's samples.
    Power(f32),
    /// From a 2018 BSDF under MIS or path tracing: the emitter or environment it finds
    /// weighed by the balance heuristic against that light's one sample.
    Balance(f32),
}

impl Continuation {
    /// A mirror or refraction ray.
    pub fn delta(dir: Vec3, weight: Rgb) -> Continuation {
        Continuation { dir, weight, drawn: Drawn::Alone, emission_only: false }
    }
}

/// The shading situation at a hit.
#[derive(Clone, Copy, Debug)]
pub struct Local<'a> {
    /// Unit shading normal.
    pub n: Vec3,
    /// Unit direction towards the viewer.
    pub wo: Vec3,
    /// Texture coordinates, where the surface has them.
    pub uv: Option<Vec2>,
    /// The scene's textures.
    pub textures: &'a [Texture],
    /// A point of `[0, 1)²` for shaders that sample a direction (rough Metal).
    pub sample: Vec2,
}

/// The closed set of reflection models the format knows (`<shader type="…">`).
#[derive(Clone, Debug, PartialEq)]
pub enum Model {
    Lambertian(Lambertian),
    Phong(Phong),
    CookTorrance(CookTorrance),
    Glass(Glass),
    Glazed(Glazed),
    Metal(Metal),
    /// `RGBNormals`: colour `(n + 1)/2`, independent of the lights.
    RgbNormals,
    /// A 2018 `<bsdf>`: light `f(l, v)·(n·l)·E` from each light it samples, and what else
    /// its integrator's estimator adds.
    Bsdf(Bsdf, Estimator),
    /// The surface of a 2018 RectangleLight: `radiance` seen from the side its unit
    /// `normal` faces, black from behind, reflecting nothing; `area` its size.
    Emitter {
        radiance: Rgb,
        normal: Vec3,
        area: f32,
    },
    /// A colour independent of lights and view: the 2018 `ReflectanceIntegrator`'s
    /// diffuse reflectance.
    Flat(Rgb),
}

/// How the 2018 model's integrator estimates the light a BSDF reflects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// Each light (and the environment) sampled once per hit.
    LightSampling,
    /// Point lights as under light sampling, and one direction drawn from the BSDF whose
    /// ray brings back what it finds emitted, weighted `f·|n·ω|/p(ω)`.
    BsdfSampling,
    /// Both, each weighted by the balance heuristic against the other strategy's density
    /// for its direction ([`Shader::balanced`]; point lights' samples weigh 1).
    Mis,
    /// As `Mis`, the BSDF's direction traced on (its hit shaded in full: emission weighed
    /// as above, lights, a direction of its own).
    PathTracing,
}

/// A reflection model and the texture that replaces its diffuse colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Shader {
    pub model: Model,
    pub texture: Option<TextureId>,
}

impl Shader {
    /// How many Glazed coats are stacked (0 for a plain shader); shading recurses once
    /// per coat, so the loader bounds it by [`MAX_COATS`].
    pub fn coats(&self) -> usize {
        let (mut n, mut s) = (0, self);
        while let Model::Glazed(g) = &s.model {
            n += 1;
            s = &g.substrate;
        }
        n
    }

    /// An untextured shader.
    pub fn new(model: Model) -> Shader {
        Shader { model, texture: None }
    }

    /// The diffuse colour: the texel at the hit's texture coordinates, else `base`.
    fn diffuse(&self, base: Rgb, local: &Local) -> Rgb {
        match (self.texture, local.uv) {
            (Some(t), Some(uv)) => local.textures[t.0 as usize].lookup(uv),
            _ => base,
        }
    }

    /// Whether the shader's continuation rays need a random sample (`Local::sample`).
    pub fn samples_directions(&self) -> bool {
        match &self.model {
            Model::Metal(m) => m.samples_directions(),
            Model::Glass(g) => g.drawn,
            Model::Bsdf(_, estimator) => *estimator != Estimator::LightSampling,
            Model::Glazed(g) => g.substrate.samples_directions(),
            _ => false,
        }
    }

    /// Whether the shader's light samples and its BSDF's directions share the light they
    /// both can find by the balance heuristic ([`Estimator::Mis`],
    /// [`Estimator::PathTracing`]): one sample each.
    pub fn balanced(&self) -> bool {
        matches!(self.model, Model::Bsdf(_, Estimator::Mis | Estimator::PathTracing))
    }

    /// The weight of light sample `s` (towards `s.wi`): the balance heuristic against the
    /// BSDF's density for `s.wi` under MIS for an area light's sample, else 1.
    pub fn light_weight(&self, local: &Local, s: &crate::light::LightSample) -> f32 {
        match (&self.model, s.pdf) {
            (Model::Bsdf(b, _), Some(p)) if self.balanced() => {
                crate::sampler::balance(p, b.pdf(local.n, s.wi, local.wo))
            }
            _ => 1.0,
        }
    }

    /// For an emitter seen at `distance`, the density per steradian its light's samples
    /// give the direction it is seen in, `r²/(A·|cos θ_l|)` (which a BSDF-drawn ray that
    /// finds it weighs itself against); `None` for other shaders.
    pub fn emission_pdf(&self, local: &Local, distance: f32) -> Option<f32> {
        match self.model {
            Model::Emitter { normal, area, .. } => {
                Some(distance * distance / (area * local.wo.dot(normal).abs()))
            }
            _ => None,
        }
    }

    /// Whether the environment, importance-sampled, lights the shader directly: a glossy
    /// lobe's (with multiple importance sampling against the lobe) or a 2018 BSDF's (light
    /// sampling alone: [`Shader::glossy`] gives it density 0).
    pub fn lit_by_environment(&self) -> bool {
        match self.model {
            Model::Bsdf(_, estimator) => estimator != Estimator::BsdfSampling,
            // A drawn glass ray finds the environment itself.
            Model::Glass(_) => false,
            _ => self.samples_directions(),
        }
    }

    /// Whether the shader responds to lights (so shadow rays are worth tracing).
    pub fn uses_lights(&self) -> bool {
        match &self.model {
            Model::Lambertian(_) | Model::Phong(_) | Model::CookTorrance(_) => true,
            Model::Bsdf(..) => true,
            Model::Metal(m) => m.roughness > 0.0,
            Model::Glass(_) | Model::RgbNormals | Model::Emitter { .. } | Model::Flat(_) => false,
            Model::Glazed(g) => g.substrate.uses_lights(),
        }
    }

    /// Light towards `wo` due to one light from `wi` with irradiance `e = I/r²`; the caller
    /// has checked that `n·wi > 0` and that the light is visible.
    pub fn direct(&self, local: &Local, wi: Vec3, e: Rgb) -> Rgb {
        let (n, wo) = (local.n, local.wo);
        match &self.model {
            Model::Lambertian(s) => s.direct(self.diffuse(s.diffuse, local), n, wi, e),
            Model::Phong(s) => s.direct(self.diffuse(s.diffuse, local), n, wo, wi, e),
            Model::CookTorrance(s) => s.direct(self.diffuse(s.diffuse, local), n, wo, wi, e),
            Model::Glazed(g) => g.substrate.direct(local, wi, e) * (1.0 - fresnel(n, wo, g.ior)),
            Model::Metal(m) => m.direct(n, wo, wi, e),
            Model::Bsdf(b, _) => b.eval(self.diffuse(b.diffuse(), local), n, wi, wo) * e * n.dot(wi),
            Model::Glass(_) | Model::RgbNormals | Model::Emitter { .. } | Model::Flat(_) => Rgb::BLACK,
        }
    }

    /// The glossy lobe of a shader that samples directions, seen towards `wi`: the
    /// reflected share of light arriving from `wi`, `f(wo, wi)·(n·wi)` (times `1 − F` under
    /// each Glazed coat), and the density its [`Shader::continuations`] draw `wi` with; for
    /// a 2018 BSDF its whole `f·|n·wi|` and density 0 (no continuation draws `wi`), or
    /// under MIS the BSDF's density. `None` for shaders without one.
    pub fn glossy(&self, local: &Local, wi: Vec3) -> Option<(Rgb, f32)> {
        match &self.model {
            Model::Bsdf(b, estimator) if *estimator != Estimator::BsdfSampling => {
                let f = b.eval(self.diffuse(b.diffuse(), local), local.n, wi, local.wo);
                let pdf = if self.balanced() { b.pdf(local.n, wi, local.wo) } else { 0.0 };
                Some((f * local.n.dot(wi).abs(), pdf))
            }
            Model::Metal(m) if m.samples_directions() => Some(m.lobe(local.n, local.wo, wi)),
            Model::Glazed(g) => {
                let (f, pdf) = g.substrate.glossy(local, wi)?;
                Some((f * (1.0 - fresnel(local.n, local.wo, g.ior)), pdf))
            }
            _ => None,
        }
    }

    /// Light-independent colour.
    pub fn emitted(&self, local: &Local) -> Rgb {
        let n = local.n;
        match &self.model {
            Model::RgbNormals => Rgb::new(n.x + 1.0, n.y + 1.0, n.z + 1.0) * 0.5,
            Model::Emitter { radiance, normal, .. } if local.wo.dot(*normal) > 0.0 => *radiance,
            Model::Flat(c) => *c,
            Model::Glazed(g) => g.substrate.emitted(local) * (1.0 - fresnel(n, local.wo, g.ior)),
            _ => Rgb::BLACK,
        }
    }

    /// Appends to `out` every ray to trace and its weight, in the order their radiance is
    /// added: a Glazed coat's mirror ray first, then its substrate's, each weighted by
    /// `1 − R`. (`out` is the caller's, kept between hits: nothing is allocated per hit.)
    pub fn continuations(&self, local: &Local, out: &mut Vec<Continuation>) {
        match &self.model {
            Model::Glass(g) => g.continuations(local.n, local.wo, local.sample.x, &mut |c| out.push(c)),
            Model::Metal(m) => m.continuations(local.n, local.wo, local.sample, &mut |c| out.push(c)),
            Model::Bsdf(b, estimator) => {
                if let Bsdf::Glazed { ior, .. } = b {
                    let r = fresnel(local.n, local.wo, *ior);
                    if r > 0.0 {
                        out.push(Continuation::delta(reflect(local.wo, local.n), Rgb::splat(r)));
                    }
                }
                if *estimator == Estimator::LightSampling {
                    return;
                }
                if let Some((dir, f, pdf)) =
                    b.sample(self.diffuse(b.diffuse(), local), local.n, local.wo, local.sample)
                {
                    let weight = f * (local.n.dot(dir).abs() / pdf);
                    let drawn = if self.balanced() { Drawn::Balance(pdf) } else { Drawn::Alone };
                    let emission_only = *estimator != Estimator::PathTracing;
                    out.push(Continuation { dir, weight, drawn, emission_only });
                }
            }
            Model::Glazed(g) => {
                let r = fresnel(local.n, local.wo, g.ior);
                out.push(Continuation::delta(reflect(local.wo, local.n), Rgb::splat(r)));
                let first = out.len();
                g.substrate.continuations(local, out);
                for c in &mut out[first..] {
                    c.weight = c.weight * (1.0 - r);
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn local(n: Vec3, wo: Vec3) -> Local<'static> {
        Local { n, wo, uv: None, textures: &[], sample: Vec2::ZERO }
    }

    #[test]
    fn glazed_splits_between_mirror_and_substrate() {
        let substrate = Shader::new(Model::Lambertian(Lambertian { diffuse: Rgb::WHITE }));
        let glazed = Shader::new(Model::Glazed(Glazed { ior: 1.5, substrate: Box::new(substrate.clone()) }));
        let l = local(Vec3::Z, Vec3::Z);
        let r = 0.04; // ((1.5 − 1)/(1.5 + 1))²
        let mut rays = Vec::new();
        glazed.continuations(&l, &mut rays);
        assert_eq!(rays.len(), 1);
        assert_relative_eq!(rays[0].weight.g, r, epsilon = 1e-6);
        assert_relative_eq!(rays[0].dir.z, 1.0);
        let d = glazed.direct(&l, Vec3::Z, Rgb::WHITE);
        assert_relative_eq!(d.g, 1.0 - r, epsilon = 1e-6);
        assert!(glazed.uses_lights());
    }

    #[test]
    fn glazed_over_glass_keeps_both_continuations() {
        let glazed = Shader::new(Model::Glazed(Glazed {
            ior: 0.0,
            substrate: Box::new(Shader::new(Model::Glass(Glass { ior: 1.5, drawn: false }))),
        }));
        let mut total = 0.0;
        let mut rays = Vec::new();
        glazed.continuations(&local(Vec3::Z, Vec3::Z), &mut rays);
        rays.iter().for_each(|c| total += c.weight.b);
        assert_relative_eq!(total, 1.0, epsilon = 1e-6);
    }

    #[test]
    fn rgb_normals_maps_normals_to_colours() {
        let c = Shader::new(Model::RgbNormals).emitted(&local(-Vec3::X, Vec3::Z));
        assert_eq!(c, Rgb::new(0.0, 0.5, 0.5));
    }
}
