//! The loader's part for the course's 2018 model (docs/scene-format.md §11): `<integrator>`
//! and `<bsdf>`, and the rule that a scene is either the 2015 model (`<shader>`s) or the
//! 2018 one, never both.

use super::loader::{Loader, Named, Result};
use super::names::names;
use super::xml::Element;
use super::LoadError;
use crate::environment::Environment;
use crate::geometry::{MeshArrays, Shape};
use crate::light::Light;
use crate::math::{Rgb, Vec3};
use crate::shader::Estimator::{BsdfSampling, LightSampling, Mis, PathTracing};
use crate::shader::{Bsdf, Distribution, Glass, Microfacet, Model, Shader, ShaderId, MAX_COATS};

names! {
    enum IntegratorType {
        PointLight = "PointLightIntegrator",
        LightSampling = "LightSamplingIntegrator",
        BsdfSampling = "BSDFSamplingIntegrator",
        Mis = "MISIntegrator",
        RgbNormals = "RGBNormals",
        Reflectance = "ReflectanceIntegrator",
        PathTracer = "PathTracer",
    }
}

names! {
    enum EnvironmentType {
        Cubemap = "Cubemap",
    }
}

names! {
    enum BsdfType {
        Lambertian = "LambertianBSDF",
        Microfacet = "MicrofacetBSDF",
        Glass = "GlassBSDF",
        Glazed = "GlazedBSDF",
    }
}

names! {
    /// The children of `<bsdf>` (each type takes some).
    enum BsdfField {
        DiffuseColor = "diffuseColor",
        SpecularColor = "specularColor",
        Roughness = "roughness",
        RefractiveIndex = "refractiveIndex",
        Disttype = "disttype",
        Substrate = "substrate",
    }
}

/// Which of the two models a scene element belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// The 2015 assignment's `<shader>`s, shaded Whitted-style.
    Whitted,
    /// The 2018 framework's `<integrator>` and `<bsdf>`s.
    Physical,
}

impl<'a> Loader<'a> {
    /// Records that element `e` belongs to `style`: an error when the scene already used
    /// the other model.
    pub(super) fn style(&mut self, e: &'a Element, style: Style) -> Result<()> {
        match self.style {
            None => self.style = Some((style, e)),
            Some((first, at)) if first != style => {
                let (line, _) = self.position(at);
                let message = format!(
                    "<{}> in a scene that uses <{}> (line {line}): a scene is either the 2015 model \
                     (<shader>s) or the 2018 one (<integrator>, <bsdf>s), not both",
                    e.name, at.name
                );
                return Err(self.error(e, message));
            }
            Some(_) => {}
        }
        Ok(())
    }

    /// `<integrator type="…">`: the estimators of the 2018 model ([`Loader::finish_physical`]).
    pub(super) fn integrator(&mut self, e: &'a Element) -> Result<()> {
        self.style(e, Style::Physical)?;
        if let Some(c) = e.children.first() {
            return Err(self.error(c, "<integrator> takes no children"));
        }
        self.integrator = Some(self.kind::<IntegratorType>(e, "integrator")?);
        Ok(())
    }

    /// `<environment type="Cubemap">` (the fields of `<cubemap>`, §8): under light
    /// sampling also a light, sampled by its brightness once per hit.
    pub(super) fn environment_light(&mut self, e: &'a Element) -> Result<Environment> {
        self.style(e, Style::Physical)?;
        match self.kind::<EnvironmentType>(e, "environment")? {
            EnvironmentType::Cubemap => self.cubemap(e),
        }
    }

    /// Parses a `<bsdf>` definition (or follows a ref to one) and returns its id as a
    /// shader. A MicrofacetBSDF's `roughness` and `refractiveIndex` take effect through a
    /// `<disttype>` (0 Beckmann, 1 GGX) after them, as in the framework, whose setter
    /// builds the distribution from the values set so far; without one it is Beckmann with
    /// α = 0.5, η = 1.5.
    pub(super) fn bsdf(&mut self, e: &'a Element) -> Result<ShaderId> {
        self.style(e, Style::Physical)?;
        if let Some(name) = e.attr("ref") {
            return self.lookup(e, name, "bsdf", |named| match named {
                Named::Bsdf(id) => Some(id),
                _ => None,
            });
        }
        use BsdfField::*;
        let kind = self.kind::<BsdfType>(e, "bsdf")?;
        let known: &[BsdfField] = match kind {
            BsdfType::Lambertian => &[DiffuseColor],
            BsdfType::Microfacet => &[DiffuseColor, SpecularColor, Roughness, RefractiveIndex, Disttype],
            BsdfType::Glass => &[RefractiveIndex],
            BsdfType::Glazed => &[RefractiveIndex, Substrate],
        };
        let (mut diffuse, mut specular) = (Rgb::WHITE, Rgb::WHITE);
        let (mut alpha, mut eta) = (0.5, 1.5);
        let mut lobe = Microfacet::new(Distribution::Beckmann, alpha, eta);
        let mut substrate = None;
        for (field, c) in self.fields(e, known)? {
            match field {
                DiffuseColor => diffuse = self.rgb(c)?,
                SpecularColor => specular = self.rgb(c)?,
                Roughness => alpha = self.positive(c)?,
                RefractiveIndex => eta = self.positive(c)?,
                Disttype => {
                    let distribution = self.value(c, "0 (Beckmann) or 1 (GGX)", |s| match s {
                        "0" => Some(Distribution::Beckmann),
                        "1" => Some(Distribution::Ggx),
                        _ => None,
                    })?;
                    lobe = Microfacet::new(distribution, alpha, eta);
                }
                Substrate => substrate = Some((c, self.bsdf(c)?)),
            }
        }
        let model = match kind {
            BsdfType::Lambertian => Model::Bsdf(Bsdf::Lambertian { diffuse }, LightSampling),
            BsdfType::Microfacet => Model::Bsdf(Bsdf::Microfacet { diffuse, specular, lobe }, LightSampling),
            // Both default to index 1.5, the framework's.
            BsdfType::Glass => Model::Glass(Glass { ior: eta, drawn: true }),
            BsdfType::Glazed => {
                let (at, id) = substrate.ok_or_else(|| self.error(e, "a GlazedBSDF needs a <substrate>"))?;
                let Model::Bsdf(substrate, _) = self.shaders[id.0 as usize].model.clone() else {
                    return Err(self.error(
                        at,
                        "a GlazedBSDF's substrate must be a Lambertian, Microfacet or Glazed BSDF",
                    ));
                };
                if coats(&substrate) >= MAX_COATS {
                    return Err(self.error(e, format!("GlazedBSDF coats stacked deeper than {MAX_COATS}")));
                }
                Model::Bsdf(Bsdf::Glazed { ior: eta, substrate: Box::new(substrate) }, LightSampling)
            }
        };
        let id = ShaderId(self.shaders.len() as u32);
        self.shaders.push(Shader::new(model));
        if let Some(name) = e.attr("name") {
            self.names.insert(name.to_string(), Named::Bsdf(id));
        }
        Ok(id)
    }

    /// What the 2018 model changes once the scene is read: its default BSDF is a white
    /// LambertianBSDF (with its 1/π); its default integrator is LightSamplingIntegrator;
    /// each RectangleLight is geometry too (an emitter, [`Loader::emitter`]); the
    /// point-light integrator sees point lights only (the others are dropped, a warning)
    /// and traces no mirror or refraction rays ([`without_recursion`]); BSDF sampling,
    /// MIS and path tracing draw a direction from each BSDF ([`crate::shader::Estimator`]);
    /// the diagnostic integrators colour every surface by its normal, `(n + 1)/2`
    /// (`RGBNormals`), or by its BSDF's diffuse reflectance (`ReflectanceIntegrator`: a
    /// GlassBSDF's is black, a GlazedBSDF's its substrate's, an emitter's black, as the
    /// framework's black LambertianBSDF on a light's surface).
    ///
    /// For these BSDFs (no mirror or refraction lobes) and lights, light sampling is what
    /// ray2's renderer does for every scene: each light sampled once per eye sample (a
    /// rectangle uniformly over its area, `L·cos θ_l·A/r²`), shadow-tested, weighed by
    /// `f·(n·l)`, plus what a surface emits towards the eye.
    pub(super) fn finish_physical(&mut self) -> Result<()> {
        if self.style.map(|(s, _)| s) != Some(Style::Physical) {
            return Ok(());
        }
        if let Some(id) = self.default_shader {
            let white = Bsdf::Lambertian { diffuse: Rgb::WHITE };
            self.shaders[id.0 as usize] = Shader::new(Model::Bsdf(white, LightSampling));
        }
        for light in self.lights.clone() {
            if let Light::Rectangle { centre, half_u, half_v, normal, intensity } = light {
                self.emitter(centre, half_u, half_v, normal, intensity)?;
            }
        }
        let sampled = match self.integrator {
            Some(IntegratorType::BsdfSampling) => {
                // Area lights and the environment are found by the BSDF's rays, point
                // lights sampled as ever.
                self.lights.retain(|l| matches!(l, Light::Point { .. }));
                Some(BsdfSampling)
            }
            Some(IntegratorType::Mis) => Some(Mis),
            Some(IntegratorType::PathTracer) => Some(PathTracing),
            _ => None,
        };
        if let Some(sampling) = sampled {
            for shader in &mut self.shaders {
                if let Model::Bsdf(_, estimator) = &mut shader.model {
                    *estimator = sampling;
                }
            }
        }
        if let Some(kind @ (IntegratorType::RgbNormals | IntegratorType::Reflectance)) = self.integrator {
            for shader in &mut self.shaders {
                shader.model = match (kind, &shader.model) {
                    (IntegratorType::RgbNormals, _) => Model::RgbNormals,
                    (_, Model::Bsdf(b, _)) => Model::Flat(b.diffuse()),
                    _ => Model::Flat(Rgb::BLACK),
                };
                shader.texture = None;
            }
            self.lights.clear();
        }
        if self.integrator == Some(IntegratorType::PointLight) {
            for shader in &mut self.shaders {
                shader.model = without_recursion(&shader.model);
            }
            let before = self.lights.len();
            self.lights.retain(|l| matches!(l, Light::Point { .. }));
            if self.lights.len() < before {
                let dropped = before - self.lights.len();
                let path = self.path.display();
                self.warnings.push(format!(
                    "{path}: PointLightIntegrator ignores the {dropped} lights that are not PointLights"
                ));
            }
        }
        Ok(())
    }

    /// A RectangleLight's surface, as the framework adds it: two triangles that camera and
    /// shadow rays hit, emitting `intensity` towards `normal` and black behind. It lies a
    /// hair (10⁻⁴ of the light's size and distance from the origin) behind the plane its
    /// light samples are drawn from, so a shadow ray towards the light, which ends at its
    /// sample, never hits the light's own surface.
    fn emitter(
        &mut self,
        centre: Vec3,
        half_u: Vec3,
        half_v: Vec3,
        normal: Vec3,
        intensity: Rgb,
    ) -> Result<()> {
        let hair = 1e-4 * (centre.length() + half_u.length() + half_v.length());
        let c = centre - normal * hair;
        let positions =
            vec![c - half_u - half_v, c + half_u - half_v, c + half_u + half_v, c - half_u + half_v];
        let arrays =
            MeshArrays { positions, triangles: vec![[0, 1, 2], [0, 2, 3]], normals: None, uvs: None };
        let mesh = arrays.finish().map_err(|m| LoadError::file(self.path, m))?;
        let id = ShaderId(self.shaders.len() as u32);
        let area = 4.0 * half_u.length() * half_v.length();
        self.shaders.push(Shader::new(Model::Emitter { radiance: intensity, normal, area }));
        self.meshes.push((Shape::Mesh(mesh), id));
        Ok(())
    }
}

/// How many Glazed coats `b` stacks.
fn coats(mut b: &Bsdf) -> usize {
    let mut n = 0;
    while let Bsdf::Glazed { substrate, .. } = b {
        (n, b) = (n + 1, substrate);
    }
    n
}

/// What a shader is under the point-light integrator, which never recurses: a GlassBSDF
/// reflects nothing it is lit by (black), a GlazedBSDF is its substrate.
fn without_recursion(model: &Model) -> Model {
    match model {
        Model::Glass(_) => Model::Bsdf(Bsdf::Lambertian { diffuse: Rgb::BLACK }, LightSampling),
        Model::Bsdf(b, _) => {
            let mut b = b;
            while let Bsdf::Glazed { substrate, .. } = b {
                b = substrate;
            }
            Model::Bsdf(b.clone(), LightSampling)
        }
        other => other.clone(),
    }
}
