//! Turns the XML element tree into a [`Scene`] (docs/scene-format.md §1–§9).
//!
//! Element names are case-insensitive. `name="n"` on any element registers it once it is
//! parsed; `ref="n"` stands for that element (the same shader object; a copy of a value or
//! surface). Every unknown element or type is an error with a position and, where a known
//! name is close, a suggestion.

use super::error::{echo, suggest};
use super::names::{names, Names};
use super::physical::{IntegratorType, Style};
use super::xml::Element;
use super::{LoadError, Scene, Shading};
use crate::accel::AccelKind;
use crate::camera::{Camera, Projection, View};
use crate::environment::{EnvSampling, Environment};
use crate::geometry::{Cylinder, Instance, Mesh, Shape, Sphere};
use crate::image::MAX_PIXELS;
use crate::light::Light;
use crate::math::{Affine3A, Rgb, Vec3};
use crate::shader::{Shader, ShaderId};
use crate::texture::{Texture, TextureId};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest image accepted: 65,536 pixels a side and [`MAX_PIXELS`] in all.
pub const MAX_IMAGE_SIDE: u32 = 1 << 16;
/// Largest `<samples>` accepted (per pixel).
pub const MAX_SAMPLES: u32 = 1 << 16;
/// Largest magnitude of a coordinate or length in a scene (positions, directions, sizes,
/// and every surface's world-space bounds): 10¹⁷, a tenth of Embree's range for ray
/// origins, directions and vertices (`FLT_LARGE` = 1.844·10¹⁸), so that the sums the
/// camera and the shading form from a few of them stay inside that range.
pub const MAX_COORDINATE: f32 = 1e17;

/// What a name was registered as.
#[derive(Clone, Copy)]
pub(super) enum Named<'a> {
    Shader(ShaderId),
    /// A 2018 `<bsdf>` (held as a shader).
    Bsdf(ShaderId),
    Texture(TextureId),
    /// Anything else: the element, re-read where it is referenced, and what it was.
    Element(&'a Element, &'static str),
}

pub(super) type Result<T> = std::result::Result<T, LoadError>;

/// The loader's state while it walks the tree; `surfaces.rs` and `materials.rs` add the
/// surface and shader parts.
pub(super) struct Loader<'a> {
    pub(super) path: &'a Path,
    /// The scene text, for error positions.
    src: &'a str,
    pub(super) dir: PathBuf,
    pub(super) names: HashMap<String, Named<'a>>,
    pub(super) shaders: Vec<Shader>,
    pub(super) default_shader: Option<ShaderId>,
    pub(super) textures: Vec<Texture>,
    pub(super) environment: Option<Environment>,
    /// Boxes, each with its shader.
    pub(super) meshes: Vec<(Shape, ShaderId)>,
    pub(super) spheres: Vec<Sphere>,
    pub(super) sphere_shaders: Vec<ShaderId>,
    pub(super) cylinders: Vec<Cylinder>,
    pub(super) cylinder_shaders: Vec<ShaderId>,
    /// Every `<surface type="Mesh">` and its shader, sharing one loaded mesh per file.
    pub(super) instances: Vec<(Instance, ShaderId)>,
    /// The meshes loaded so far, by path.
    pub(super) mesh_files: HashMap<PathBuf, Arc<Mesh>>,
    pub(super) warnings: Vec<String>,
    /// What the surfaces so far cost against the budget, in bytes (`surfaces::surface_bytes`).
    pub(super) bytes: u64,
    /// The memory budget when loading started, in bytes.
    pub(super) budget: u64,
    /// The files read so far (meshes, textures, maps), in order.
    pub(super) inputs: Vec<PathBuf>,
    pub(super) lights: Vec<Light>,
    /// The model of the scene (`physical::Style`) and its first element.
    pub(super) style: Option<(Style, &'a Element)>,
    /// The 2018 model's `<integrator>`, once read.
    pub(super) integrator: Option<IntegratorType>,
}

names! {
    /// The children of `<scene>`.
    enum SceneField {
        Camera = "camera",
        Image = "image",
        Samples = "samples",
        Exposure = "exposure",
        BackColor = "backColor",
        Light = "light",
        Surface = "surface",
        Shader = "shader",
        Texture = "texture",
        Cubemap = "cubemap",
        AccelStruct = "accelStruct",
        Integrator = "integrator",
        Bsdf = "bsdf",
        Environment = "environment",
    }
}

names! {
    /// The children of `<camera>`: a parallel camera takes the first six.
    enum ViewField {
        ViewPoint = "viewPoint",
        ViewDir = "viewDir",
        ViewUp = "viewUp",
        ProjNormal = "projNormal",
        ViewWidth = "viewWidth",
        ViewHeight = "viewHeight",
        ProjDistance = "projDistance",
        Aperture = "aperture",
        FocusDistance = "focusDistance",
    }
}

names! {
    enum CameraType {
        Perspective = "PerspectiveCamera",
        Parallel = "ParallelCamera",
        Orthographic = "OrthographicCamera",
    }
}

names! {
    enum LightType {
        Point = "PointLight",
        Directional = "DirectionalLight",
        Spot = "SpotLight",
        Rectangle = "RectangleLight",
    }
}

names! {
    /// The children of `<light>` (each type takes some).
    enum LightField {
        Position = "position",
        Direction = "direction",
        NormalDir = "normalDir",
        UpDir = "upDir",
        Intensity = "intensity",
        BeamAngle = "beamAngle",
        FalloffAngle = "falloffAngle",
        Width = "width",
        Height = "height",
    }
}

names! {
    enum AccelType {
        Bvh = "Bvh",
        Naive = "NaiveAccelStruct",
        Embree = "Embree",
    }
}

/// Parses a number, rejecting NaN and infinities.
fn finite(word: &str) -> Option<f32> {
    word.parse::<f32>().ok().filter(|x| x.is_finite())
}

impl<'a> Loader<'a> {
    pub(super) fn new(path: &'a Path, src: &'a str) -> Loader<'a> {
        Loader {
            path,
            src,
            dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
            names: HashMap::new(),
            shaders: Vec::new(),
            default_shader: None,
            textures: Vec::new(),
            environment: None,
            meshes: Vec::new(),
            spheres: Vec::new(),
            sphere_shaders: Vec::new(),
            cylinders: Vec::new(),
            cylinder_shaders: Vec::new(),
            instances: Vec::new(),
            mesh_files: HashMap::new(),
            warnings: Vec::new(),
            bytes: 0,
            budget: crate::memory::budget(),
            inputs: Vec::new(),
            lights: Vec::new(),
            style: None,
            integrator: None,
        }
    }

    pub(super) fn error(&self, e: &Element, message: impl Into<String>) -> LoadError {
        LoadError::at(self.path, self.position(e), message)
    }

    /// Element `e`'s line and column in the scene file.
    pub(super) fn position(&self, e: &Element) -> (u32, u32) {
        super::xml::position(self.src, e.offset)
    }

    /// The children of `e` with their canonical field names; an unknown child is an error.
    pub(super) fn fields<F: Names>(&self, e: &'a Element, known: &[F]) -> Result<Vec<(F, &'a Element)>> {
        e.children
            .iter()
            .map(|c| match known.iter().find(|k| k.name().eq_ignore_ascii_case(&c.name)) {
                Some(&k) => Ok((k, c)),
                None => {
                    let names: Vec<&str> = known.iter().map(|k| k.name()).collect();
                    let hint = suggest(&c.name, &names)
                        .map(|s| format!(" (did you mean <{s}>?)"))
                        .unwrap_or_default();
                    let message = format!("unknown element <{}> in <{}>{hint}", echo(&c.name), echo(&e.name));
                    Err(self.error(c, message))
                }
            })
            .collect()
    }

    /// The `type=` of `e`, one of `T`'s names (any case).
    pub(super) fn kind<T: Names>(&self, e: &Element, what: &str) -> Result<T> {
        let Some(t) = e.attr("type") else {
            let message = format!("<{}> needs a type= (one of {})", echo(&e.name), T::names().join(", "));
            return Err(self.error(e, message));
        };
        T::named(t).ok_or_else(|| {
            let types = T::names();
            let hint = suggest(t, &types).map(|s| format!("did you mean \"{s}\"? ")).unwrap_or_default();
            let t = echo(t);
            self.error(e, format!("unknown {what} type \"{t}\" ({hint}expected one of {})", types.join(", ")))
        })
    }

    /// Follows `ref=` to the element it names, which must have been registered as `what`.
    pub(super) fn deref(&self, e: &'a Element, what: &'static str) -> Result<&'a Element> {
        let Some(name) = e.attr("ref") else {
            return Ok(e);
        };
        self.lookup(e, name, what, |named| match named {
            Named::Element(target, _) => Some(target),
            _ => None,
        })
    }

    /// What `ref="name"` on `e` stands for, which must be a `what`, as `pick` takes it
    /// out of its entry (`None` for an entry of another form).
    pub(super) fn lookup<T>(
        &self,
        e: &Element,
        name: &str,
        what: &str,
        pick: impl FnOnce(Named<'a>) -> Option<T>,
    ) -> Result<T> {
        let named = self.names.get(name).copied().ok_or_else(|| {
            let message =
                format!("undefined reference \"{}\" (names must be defined before use)", echo(name));
            self.error(e, message)
        })?;
        let kind = match named {
            Named::Shader(_) => "shader",
            Named::Bsdf(_) => "bsdf",
            Named::Texture(_) => "texture",
            Named::Element(_, kind) => kind,
        };
        match pick(named) {
            Some(value) if kind == what => Ok(value),
            _ => Err(self.error(e, format!("\"{}\" names a {kind}, not a {what}", echo(name)))),
        }
    }

    /// Registers `e` under its `name=` as a `what`, if it has one and is not itself a ref.
    pub(super) fn register(&mut self, e: &'a Element, what: &'static str) {
        if let (Some(name), None) = (e.attr("name"), e.attr("ref")) {
            self.names.insert(name.to_string(), Named::Element(e, what));
        }
    }

    /// A leaf value: the element's trimmed text parsed by `parse`, described as `expected`.
    /// A `ref` to a value elsewhere is checked as this field: the error names the field
    /// where the value is used, at the use's position.
    pub(super) fn value<T>(
        &mut self,
        e: &'a Element,
        expected: &str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<T> {
        let target = self.deref(e, "value")?;
        if let Some(c) = target.children.first() {
            return Err(self.error(c, format!("<{}> holds a value, not elements", echo(&target.name))));
        }
        let text = target.text.trim();
        let v = parse(text).ok_or_else(|| {
            let source = match e.attr("ref") {
                Some(name) => format!(" (the value of \"{}\")", echo(name)),
                None => String::new(),
            };
            let message = format!("<{}> must be {expected}, found \"{}\"{source}", echo(&e.name), echo(text));
            self.error(e, message)
        })?;
        self.register(e, "value");
        Ok(v)
    }

    pub(super) fn positive(&mut self, e: &'a Element) -> Result<f32> {
        self.value(e, "a positive number", |s| finite(s).filter(|x| *x > 0.0))
    }

    pub(super) fn non_negative(&mut self, e: &'a Element) -> Result<f32> {
        self.value(e, "a number ≥ 0", |s| finite(s).filter(|x| *x >= 0.0))
    }

    pub(super) fn vec3(&mut self, e: &'a Element) -> Result<Vec3> {
        self.value(e, "3 numbers", |s| {
            let v: Vec<f32> = s.split_whitespace().map(finite).collect::<Option<_>>()?;
            (v.len() == 3).then(|| Vec3::new(v[0], v[1], v[2]))
        })
    }

    /// A point, direction or scale: 3 numbers of magnitude at most [`MAX_COORDINATE`].
    pub(super) fn coordinates(&mut self, e: &'a Element) -> Result<Vec3> {
        let expected = format!("3 numbers of magnitude at most {MAX_COORDINATE:e}");
        self.value(e, &expected, |s| {
            let v: Vec<f32> = s.split_whitespace().map(finite).collect::<Option<_>>()?;
            (v.len() == 3 && v.iter().all(|x| x.abs() <= MAX_COORDINATE)).then(|| Vec3::new(v[0], v[1], v[2]))
        })
    }

    /// A length: a positive number at most [`MAX_COORDINATE`].
    pub(super) fn length(&mut self, e: &'a Element) -> Result<f32> {
        let expected = format!("a positive number at most {MAX_COORDINATE:e}");
        self.value(e, &expected, |s| finite(s).filter(|x| *x > 0.0 && *x <= MAX_COORDINATE))
    }

    pub(super) fn rgb(&mut self, e: &'a Element) -> Result<Rgb> {
        self.vec3(e).map(|v| Rgb::from_array(v.to_array()))
    }

    fn int(&mut self, e: &'a Element, expected: &str, ok: impl Fn(u32) -> bool) -> Result<u32> {
        self.value(e, expected, |s| s.parse::<u32>().ok().filter(|n| ok(*n)))
    }

    /// A file name, found as the course's framework finds it ([`Self::locate`]).
    pub(super) fn file(&mut self, e: &'a Element) -> Result<PathBuf> {
        let name = self.value(e, "a file name", |s| (!s.is_empty()).then(|| s.to_string()))?;
        self.locate(e, &name, false)
    }

    /// Where file `name` (of element `e`) is: a relative name beside the scene first, then
    /// as the framework resolves it: against the scene set's root for a scene in a
    /// subfolder of one (`data/scenes/ray1/` for `data/scenes/ray1/x/s.xml`), against its
    /// scene root `data/scenes/` (the 2018 framework's `-p` default: `../meshes/x.obj` from
    /// a scene in any sub-folder) and
    /// against the framework root itself (the nearest folder above the scene's that holds
    /// `data/`: `data/textures/…` written from the project root), then, with `from_cwd`,
    /// as given (relative to the working folder).
    /// When it is in none of them, the error names every place tried.
    pub(super) fn locate(&mut self, e: &'a Element, name: &str, from_cwd: bool) -> Result<PathBuf> {
        let beside = self.dir.join(name);
        if Path::new(name).is_absolute() || beside.exists() {
            return Ok(beside);
        }
        let mut tried = vec![beside];
        // A scene named without a folder (`ray2 render s.xml`) has the empty path as its
        // folder, which `absolute` refuses: it is the working folder.
        let dir = if self.dir.as_os_str().is_empty() { Path::new(".") } else { &self.dir };
        let scene_dir = std::path::absolute(dir).unwrap_or_else(|_| self.dir.clone());
        if let Some(root) = scene_dir.ancestors().skip(1).find(|a| a.join("data").is_dir()) {
            // The scene set's root a scene in a subfolder of it names files from (the
            // course's `data/scenes/ray1/` for `data/scenes/ray1/scenes_with_textures/x.xml`
            // naming `../../textures/Earth.png`), nearest first, then the scene root.
            let scenes = root.join("data/scenes");
            let sets = scene_dir.ancestors().skip(1).take_while(|a| a.starts_with(&scenes) && *a != scenes);
            tried.extend(sets.map(|set| set.join(name)));
            tried.push(scenes.join(name));
            tried.push(root.join(name));
        }
        if from_cwd {
            tried.push(PathBuf::from(name));
        }
        if let Some(found) = tried.iter().skip(1).find(|p| p.exists()) {
            return Ok(found.clone());
        }
        let places: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
        Err(self.error(e, format!("{}: cannot open: no such file (tried {})", echo(name), places.join(", "))))
    }

    pub(super) fn scene(mut self, root: &'a Element) -> Result<Scene> {
        let mut camera = None;
        let mut image = None;
        let mut samples = 1;
        let mut exposure = 1.0;
        let mut background = Rgb::BLACK;
        let mut accel = None;
        for (field, c) in self.fields(root, SceneField::ALL)? {
            match field {
                SceneField::Camera => camera = Some(self.camera(c)?),
                SceneField::Image => image = Some(self.image(c)?),
                SceneField::Samples => {
                    let limit = format!("a whole number from 1 to {MAX_SAMPLES}");
                    samples = self.int(c, &limit, |n| (1..=MAX_SAMPLES).contains(&n))?;
                }
                SceneField::Exposure => exposure = self.positive(c)?,
                SceneField::BackColor => background = self.rgb(c)?,
                SceneField::Light => {
                    let light = self.light(c)?;
                    self.lights.push(light);
                }
                SceneField::Surface => self.surface(c, &Affine3A::IDENTITY)?,
                SceneField::Shader => {
                    self.shader(c)?;
                }
                SceneField::Texture => {
                    self.texture(c)?;
                }
                SceneField::Cubemap => self.environment = Some(self.cubemap(c)?),
                SceneField::AccelStruct => accel = Some(self.accel(c)?),
                SceneField::Integrator => self.integrator(c)?,
                SceneField::Environment => self.environment = Some(self.environment_light(c)?),
                SceneField::Bsdf => {
                    self.bsdf(c)?;
                }
            }
        }
        self.finish_physical()?;
        let camera = camera.ok_or_else(|| self.error(root, "the scene has no <camera>"))?;
        let (width, height) = image.ok_or_else(|| self.error(root, "the scene has no <image>"))?;
        let (mut shapes, mut shading): (Vec<Shape>, Vec<Shading>) =
            self.meshes.into_iter().map(|(m, s)| (m, Shading::One(s))).unzip();
        // A mesh file used once is moved to world space; shared ones stay instances.
        drop(self.mesh_files);
        for (i, shader) in self.instances {
            shapes.push(match Arc::try_unwrap(i.mesh) {
                Ok(mesh) => Shape::Mesh(mesh.transformed(&i.transform)),
                Err(mesh) => Shape::Instance(Instance { mesh, ..i }),
            });
            shading.push(Shading::One(shader));
        }
        if !self.spheres.is_empty() {
            shapes.push(Shape::Spheres(self.spheres));
            shading.push(Shading::PerPrimitive(self.sphere_shaders));
        }
        if !self.cylinders.is_empty() {
            shapes.push(Shape::Cylinders(self.cylinders));
            shading.push(Shading::PerPrimitive(self.cylinder_shaders));
        }
        let env_sampling = match &self.environment {
            // (The point-light integrator sees the environment only where rays miss.)
            Some(env)
                if self.shaders.iter().any(Shader::lit_by_environment)
                    && self.integrator != Some(IntegratorType::PointLight) =>
            {
                EnvSampling::new(env).map_err(|m| LoadError::file(self.path, m))?
            }
            _ => None,
        };
        Ok(Scene {
            path: self.path.to_path_buf(),
            camera,
            width,
            height,
            samples: Scene::samples_per_axis(samples),
            exposure,
            background,
            environment: self.environment,
            env_sampling,
            seed: 0,
            jittered: self.integrator == Some(IntegratorType::PathTracer),
            lights: self.lights,
            shaders: self.shaders,
            textures: self.textures,
            warnings: self.warnings,
            geometry: crate::geometry::Geometry { shapes },
            shading,
            accel,
            source_digest: Sha256::digest(self.src.as_bytes()).into(),
            inputs: self.inputs,
        })
    }

    fn image(&mut self, e: &'a Element) -> Result<(u32, u32)> {
        let expected =
            format!("two whole numbers W H, each from 1 to {MAX_IMAGE_SIDE}, with W·H at most {MAX_PIXELS}");
        self.value(e, &expected, |s| {
            let v: Vec<u32> = s.split_whitespace().map(|w| w.parse().ok()).collect::<Option<_>>()?;
            let ok = v.len() == 2
                && v.iter().all(|n| (1..=MAX_IMAGE_SIDE).contains(n))
                && u64::from(v[0]) * u64::from(v[1]) <= MAX_PIXELS;
            ok.then(|| (v[0], v[1]))
        })
    }

    fn accel(&mut self, e: &'a Element) -> Result<AccelKind> {
        if let Some(c) = e.children.first() {
            return Err(self.error(c, "<accelStruct> takes no children"));
        }
        Ok(match self.kind(e, "accelStruct")? {
            AccelType::Bvh => AccelKind::Bvh,
            AccelType::Naive => AccelKind::Naive,
            AccelType::Embree => AccelKind::Embree,
        })
    }

    fn camera(&mut self, e: &'a Element) -> Result<Camera> {
        let e = self.deref(e, "camera")?;
        let projection = match self.kind(e, "camera")? {
            CameraType::Perspective => Projection::Perspective,
            CameraType::Parallel | CameraType::Orthographic => Projection::Parallel,
        };
        let known = match projection {
            Projection::Perspective => ViewField::ALL,
            Projection::Parallel => &ViewField::ALL[..6],
        };
        let mut view = View::default();
        for (field, c) in self.fields(e, known)? {
            match field {
                ViewField::ViewPoint => view.view_point = self.coordinates(c)?,
                ViewField::ViewDir => view.view_dir = self.coordinates(c)?,
                ViewField::ViewUp => view.view_up = self.coordinates(c)?,
                ViewField::ProjNormal => view.proj_normal = self.coordinates(c)?,
                ViewField::ViewWidth => view.view_width = self.length(c)?,
                ViewField::ViewHeight => view.view_height = self.length(c)?,
                ViewField::ProjDistance => view.proj_distance = self.length(c)?,
                ViewField::Aperture => view.aperture = self.aperture(c)?,
                ViewField::FocusDistance => view.focus_distance = Some(self.length(c)?),
            }
        }
        let camera = Camera::new(projection, view).map_err(|m| self.error(e, m))?;
        self.register(e, "camera");
        Ok(camera)
    }

    /// A lens diameter: 0 (a pinhole) or a length.
    fn aperture(&mut self, e: &'a Element) -> Result<f32> {
        let expected = format!("a number from 0 to {MAX_COORDINATE:e}");
        self.value(e, &expected, |s| finite(s).filter(|x| (0.0..=MAX_COORDINATE).contains(x)))
    }

    fn light(&mut self, e: &'a Element) -> Result<Light> {
        let e = self.deref(e, "light")?;
        // Ray 1 lights have no type: they are point lights.
        let kind = match e.attr("type") {
            None => LightType::Point,
            Some(_) => self.kind(e, "light")?,
        };
        use LightField::*;
        let known: &[LightField] = match kind {
            LightType::Point => &[Position, Intensity],
            LightType::Directional => &[Direction, Intensity],
            LightType::Spot => &[Position, Direction, Intensity, BeamAngle, FalloffAngle],
            LightType::Rectangle => &[Position, NormalDir, UpDir, Width, Height, Intensity],
        };
        let (mut position, mut direction, mut up) = (Vec3::ZERO, Vec3::ZERO, None);
        let mut intensity = Rgb::WHITE;
        let (mut beam, mut falloff) = (std::f32::consts::FRAC_PI_4, 0.0);
        let (mut width, mut height) = (1.0, 1.0);
        for (field, c) in self.fields(e, known)? {
            match field {
                Position => position = self.coordinates(c)?,
                Direction | NormalDir => direction = self.coordinates(c)?,
                UpDir => up = Some(self.coordinates(c)?),
                Intensity => intensity = self.rgb(c)?,
                BeamAngle => beam = self.non_negative(c)?,
                FalloffAngle => falloff = self.non_negative(c)?,
                Width => width = self.length(c)?,
                Height => height = self.length(c)?,
            }
        }
        self.register(e, "light");
        let unit = direction.try_normalize();
        if kind != LightType::Point && unit.is_none() {
            let field = if kind == LightType::Rectangle { NormalDir } else { Direction };
            return Err(self.error(e, format!("a {} needs a non-zero <{}>", kind.name(), field.name())));
        }
        let direction = unit.unwrap_or(Vec3::Z);
        Ok(match kind {
            LightType::Point => Light::Point { position, intensity },
            LightType::Directional => Light::Directional { direction, intensity },
            LightType::Spot => Light::Spot { position, direction, intensity, beam, falloff },
            LightType::Rectangle => {
                let w = direction;
                // Without upDir: +y, or +z for a light facing (nearly) up or down.
                let up = up.unwrap_or(if w.y.abs() > 0.9 { Vec3::Z } else { Vec3::Y });
                let u = up.cross(w).try_normalize().ok_or_else(|| {
                    self.error(e, "a RectangleLight's upDir is zero or parallel to its normalDir")
                })?;
                let v = w.cross(u);
                Light::Rectangle {
                    centre: position,
                    half_u: u * (width / 2.0),
                    half_v: v * (height / 2.0),
                    normal: w,
                    intensity,
                }
            }
        })
    }
}
