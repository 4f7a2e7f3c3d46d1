//! The loader's shader, texture and cubemap parts (docs/scene-format.md §5, §8, §9).

use super::loader::{Loader, Named, Result};
use super::names::{names, Names};
use super::xml::Element;
use crate::environment::{Cubemap, Environment, Equirect};
use crate::image::{read_float_image, read_pfm};
use crate::math::Rgb;
use crate::shader::{
    CookTorrance, Glass, Glazed, Lambertian, Metal, Model, Phong, Shader, ShaderId, MAX_COATS,
};
use crate::texture::{Filter, Texture, TextureId, Wrap};

/// The least Beckmann roughness `m` the lobes evaluate finitely in f32: the peak of the
/// distribution, `1/(π·m²)`, is 3·10¹¹ there and its square (the MIS weights square pdfs)
/// 10²³, where `m = 10⁻²⁰` made `m²` underflow to 0 and every lit pixel NaN. A smaller
/// roughness is a Metal's smooth limit (a mirror) and this for Cook–Torrance (whose lobe
/// of that width shows nowhere but along the mirror direction).
pub const MIN_ROUGHNESS: f32 = 1e-6;

names! {
    enum ShaderType {
        Lambertian = "Lambertian",
        Phong = "Phong",
        CookTorrance = "CookTorrance",
        Glass = "Glass",
        Glazed = "Glazed",
        Metal = "Metal",
        RgbNormals = "RGBNormals",
    }
}

names! {
    /// The children of `<shader>` (each type takes some).
    enum ShaderField {
        DiffuseColor = "diffuseColor",
        SpecularColor = "specularColor",
        Exponent = "exponent",
        Roughness = "roughness",
        RefractiveIndex = "refractiveIndex",
        Eta = "eta",
        K = "k",
        Substrate = "substrate",
        Texture = "texture",
    }
}

names! {
    enum TextureType {
        Repeat = "RepeatTexture",
        Clamp = "ClampTexture",
    }
}

names! {
    enum TextureField {
        Image = "image",
        Filter = "filter",
    }
}

names! {
    enum CubemapField {
        Filename = "filename",
        ScaleFactor = "scaleFactor",
        Filter = "filter",
    }
}

impl<'a> Loader<'a> {
    /// Parses a shader definition (or follows a ref to one) and returns its id. A nested
    /// `<substrate>` of a Glazed shader is itself a shader definition or ref.
    pub(super) fn shader(&mut self, e: &'a Element) -> Result<ShaderId> {
        self.style(e, super::physical::Style::Whitted)?;
        if let Some(name) = e.attr("ref") {
            return self.lookup(e, name, "shader", |named| match named {
                Named::Shader(id) => Some(id),
                _ => None,
            });
        }
        let kind = self.kind(e, "shader")?;
        use ShaderField::*;
        let known: &[ShaderField] = match kind {
            ShaderType::Lambertian => &[DiffuseColor, Texture],
            ShaderType::Phong => &[DiffuseColor, SpecularColor, Exponent, Texture],
            ShaderType::CookTorrance => &[DiffuseColor, SpecularColor, Roughness, RefractiveIndex, Texture],
            ShaderType::Glass => &[RefractiveIndex],
            ShaderType::Glazed => &[RefractiveIndex, Substrate],
            ShaderType::Metal => &[Eta, K, Roughness],
            ShaderType::RgbNormals => &[],
        };
        let (mut diffuse, mut specular) = (Rgb::WHITE, Rgb::WHITE);
        let (mut exponent, mut roughness) = (1.0, None);
        let (mut eta, mut k) = (None, None);
        // Glass defaults to 1 (invisible), Glazed and CookTorrance to 0 (a mirror's F = 1).
        let mut ior = if kind == ShaderType::Glass { 1.0 } else { 0.0 };
        let mut substrate = None;
        let mut texture = None;
        for (field, c) in self.fields(e, known)? {
            match field {
                DiffuseColor => diffuse = self.rgb(c)?,
                SpecularColor => specular = self.rgb(c)?,
                Exponent => exponent = self.non_negative(c)?,
                Roughness if kind == ShaderType::Metal => roughness = Some(self.non_negative(c)?),
                Roughness => roughness = Some(self.positive(c)?),
                Eta => eta = Some((c, self.rgb(c)?)),
                K => k = Some((c, self.rgb(c)?)),
                RefractiveIndex => ior = self.non_negative(c)?,
                Substrate => substrate = Some(self.shader(c)?),
                Texture => texture = Some(self.texture(c)?),
            }
        }
        let model = match kind {
            ShaderType::Lambertian => Model::Lambertian(Lambertian { diffuse }),
            ShaderType::Phong => Model::Phong(Phong { diffuse, specular, exponent }),
            ShaderType::CookTorrance => Model::CookTorrance(CookTorrance {
                diffuse,
                specular,
                roughness: roughness.unwrap_or(1.0).max(MIN_ROUGHNESS),
                ior,
            }),
            ShaderType::Metal => {
                let (Some((at_eta, eta)), Some((at_k, k))) = (eta, k) else {
                    return Err(self.error(e, "a Metal needs <eta> and <k> (its complex refractive index)"));
                };
                if eta.to_array().iter().any(|&x| x <= 0.0) {
                    return Err(self.error(at_eta, "a Metal's <eta> must be positive"));
                }
                if k.to_array().iter().any(|&x| x < 0.0) {
                    return Err(self.error(at_k, "a Metal's <k> must not be negative"));
                }
                // Below the least roughness the lobe evaluates finitely: the smooth limit.
                let roughness = roughness.filter(|&m| m >= MIN_ROUGHNESS).unwrap_or(0.0);
                Model::Metal(Metal { eta, k, roughness })
            }
            ShaderType::Glass if ior == 0.0 => {
                return Err(self.error(e, "a Glass needs a positive <refractiveIndex>"))
            }
            ShaderType::Glass => Model::Glass(Glass { ior, drawn: false }),
            ShaderType::Glazed => {
                let substrate =
                    substrate.ok_or_else(|| self.error(e, "a Glazed shader needs a <substrate>"))?;
                let substrate = Box::new(self.shaders[substrate.0 as usize].clone());
                if substrate.coats() >= MAX_COATS {
                    return Err(self.error(e, format!("Glazed coats stacked deeper than {MAX_COATS}")));
                }
                Model::Glazed(Glazed { ior, substrate })
            }
            ShaderType::RgbNormals => Model::RgbNormals,
        };
        let id = ShaderId(self.shaders.len() as u32);
        self.shaders.push(Shader { model, texture });
        if let Some(name) = e.attr("name") {
            self.names.insert(name.to_string(), Named::Shader(id));
        }
        Ok(id)
    }

    /// The white Lambertian a surface without a shader gets.
    pub(super) fn default_shader(&mut self) -> ShaderId {
        *self.default_shader.get_or_insert_with(|| {
            self.shaders.push(Shader::new(Model::Lambertian(Lambertian { diffuse: Rgb::WHITE })));
            ShaderId(self.shaders.len() as u32 - 1)
        })
    }

    /// Parses `<texture type="RepeatTexture|ClampTexture"><image>f.png</image></texture>`
    /// (or follows a ref) and returns its id.
    pub(super) fn texture(&mut self, e: &'a Element) -> Result<TextureId> {
        if let Some(name) = e.attr("ref") {
            return self.lookup(e, name, "texture", |named| match named {
                Named::Texture(id) => Some(id),
                _ => None,
            });
        }
        let wrap = match self.kind(e, "texture")? {
            TextureType::Repeat => Wrap::Repeat,
            TextureType::Clamp => Wrap::Clamp,
        };
        let (mut file, mut filter) = (None, Filter::Nearest);
        for (field, c) in self.fields(e, TextureField::ALL)? {
            match field {
                TextureField::Image => file = Some((c, self.file(c)?)),
                TextureField::Filter => filter = self.filter(c)?,
            }
        }
        let (at, path) = file.ok_or_else(|| self.error(e, "a texture needs <image>file.png</image>"))?;
        let texture = Texture::load(&path, wrap, filter).map_err(|err| self.error(at, err.to_string()))?;
        self.inputs.push(path);
        let id = TextureId(self.textures.len() as u32);
        self.textures.push(texture);
        if let Some(name) = e.attr("name") {
            self.names.insert(name.to_string(), Named::Texture(id));
        }
        Ok(id)
    }

    /// Parses `<cubemap><filename>f.pfm</filename><scaleFactor>s</scaleFactor></cubemap>`:
    /// a `.pfm` cross, or an equirectangular `.hdr` / `.exr` map. The file is looked for
    /// beside the scene, then in the working directory (where the original looked).
    pub(super) fn cubemap(&mut self, e: &'a Element) -> Result<Environment> {
        let (mut file, mut filter) = (None, None);
        let mut scale = 1.0;
        for (field, c) in self.fields(e, CubemapField::ALL)? {
            match field {
                CubemapField::Filter => filter = Some(self.filter(c)?),
                CubemapField::Filename => {
                    let name = self.value(c, "a file name", |s| (!s.is_empty()).then(|| s.to_string()))?;
                    file = Some((c, name));
                }
                CubemapField::ScaleFactor => scale = self.non_negative(c)?,
            }
        }
        let (at, name) =
            file.ok_or_else(|| self.error(e, "a cubemap needs <filename>file.pfm</filename>"))?;
        let path = self.locate(at, &name, true)?;
        let is_pfm = path.extension().is_some_and(|x| x.eq_ignore_ascii_case("pfm"));
        self.inputs.push(path.clone());
        if !is_pfm {
            let image = read_float_image(&path).map_err(|err| self.error(at, err.to_string()))?;
            let filter = filter.unwrap_or(Filter::Bilinear);
            return Ok(Environment::Equirect(Equirect { image, filter }, scale));
        }
        let pfm = read_pfm(&path).map_err(|err| self.error(at, err.to_string()))?;
        let mut cross =
            Cubemap::new(pfm, scale).map_err(|m| self.error(at, format!("{}: {m}", path.display())))?;
        cross.filter = filter.unwrap_or(Filter::Nearest);
        Ok(Environment::Cross(cross))
    }

    /// Parses `<filter>nearest|bilinear</filter>`.
    fn filter(&mut self, e: &'a Element) -> Result<Filter> {
        self.value(e, "nearest or bilinear", Filter::from_name)
    }
}
