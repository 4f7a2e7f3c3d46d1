//! A scene: resolved, validated data with no XML left, loaded from the Ray2 format.
//!
//! ```xml
//! <scene>
//!   <camera type="PerspectiveCamera">…</camera>
//!   <image>300 300</image>
//!   <shader name="blue" type="Phong">…</shader>
//!   <surface type="Sphere"><shader ref="blue"/></surface>
//!   <light><position>3 4 5</position><intensity>11 11 11</intensity></light>
//! </scene>
//! ```

mod error;
mod loader;
mod materials;
pub use materials::MIN_ROUGHNESS;
mod mesh_file;
mod names;
mod obj;
mod obj_fast;
mod physical;
mod ply;
mod ply_binary;
mod ply_lines;
mod surfaces;
pub mod xml;

pub use error::{echo, LoadError};
pub use loader::{MAX_COORDINATE, MAX_IMAGE_SIDE, MAX_SAMPLES};
pub use mesh_file::{load_mesh, MAX_MESH_BYTES};
pub use obj::{parse_obj, parse_obj_with_tobj};
pub use obj_fast::parse_simple_obj;
pub use ply::{parse_ply, parse_ply_records};
pub use ply_lines::PlyLines;

use crate::accel::AccelKind;
use crate::camera::Camera;
use crate::environment::{EnvSampling, Environment};
use crate::geometry::{Geometry, Shape, Sphere};
use crate::light::Light;
use crate::math::{Rgb, Vec2, Vec3};
use crate::ray::{Hit, Ray};
use crate::shader::{Shader, ShaderId};
use crate::texture::Texture;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The loader thread's stack: 4 KiB per level of the deepest accepted nesting.
pub const LOADER_STACK: usize = 4096 * xml::MAX_NESTING;

/// Everything needed to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it was loaded from.
    pub path: PathBuf,
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel along each axis (`s` of the s×s grid).
    pub samples: u32,
    /// Multiplies every pixel after averaging.
    pub exposure: f32,
    /// The colour of rays that miss everything, when there is no environment.
    pub background: Rgb,
    /// The `<cubemap>` seen by rays that miss everything.
    pub environment: Option<Environment>,
    /// The environment's brightness distribution, which glossy reflections sample it by;
    /// built at load time for a scene with an environment and a shader that samples
    /// directions (rough Metal). `None` turns the importance sampling off (BRDF sampling
    /// alone, as `ray2 render --no-env-sampling`).
    pub env_sampling: Option<EnvSampling>,
    /// Which random numbers the render draws (0 as loaded): renders of one scene with
    /// different seeds have independent noise (a reference for a noise measurement must
    /// not share the measured render's random numbers).
    pub seed: u64,
    /// Whether eye samples lie jittered in their strata of the pixel (the path tracer's:
    /// an unbiased estimate of the pixel's integral, as pbrt's and Mitsuba's samplers)
    /// rather than at their centres (the courses' regular supersampling, whose grid biases
    /// a sharp edge's coverage by up to half a stratum).
    pub jittered: bool,
    pub lights: Vec<Light>,
    pub shaders: Vec<Shader>,
    pub textures: Vec<Texture>,
    /// Things worth telling the user that did not stop the load (printed by the CLI).
    pub warnings: Vec<String>,
    pub geometry: Geometry,
    /// The shader of each shape of `geometry`, by the same index.
    pub shading: Vec<Shading>,
    /// The `<accelStruct>` the scene asks for, if it names one.
    pub accel: Option<AccelKind>,
    /// SHA-256 of the scene's XML text.
    pub source_digest: [u8; 32],
    /// Every file the scene read (meshes, textures, maps), in order.
    pub inputs: Vec<PathBuf>,
}

/// Relative size of the offset that lifts a secondary ray's origin off its surface (see
/// [`SurfacePoint::spawn_origin`]). f32 hit points are exact to a few ulps (≈1e-7
/// relative), so this clears self-intersection with a wide margin while staying far below
/// any feature the scenes resolve.
const ORIGIN_OFFSET: f32 = 1e-5;

/// The part of the offset that covers the rounding of `o + t·d` (≈8 ulps of its terms),
/// relative to `max|oᵢ| + max|t·dᵢ|`: it matters only when the ray came from far away.
const ORIGIN_ROUNDING: f32 = 1e-6;

/// Which shader a shape of the geometry wears (the accelerators know shapes, never
/// shaders): one for a mesh or an instance, one per primitive for the scene's sphere and
/// cylinder lists.
#[derive(Clone, Debug, PartialEq)]
pub enum Shading {
    One(ShaderId),
    PerPrimitive(Vec<ShaderId>),
}

impl Shading {
    /// The shader of primitive `prim`.
    pub fn of(&self, prim: usize) -> ShaderId {
        match self {
            Shading::One(s) => *s,
            Shading::PerPrimitive(s) => s[prim],
        }
    }
}

/// What the shaders need to know about a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The hit point `o + t·d` of the ray that found it.
    pub p: Vec3,
    /// How far a ray leaving `p` starts off the surface:
    /// `(1 + max|pᵢ|)·1e-5 + (max|oᵢ| + max|t·dᵢ|)·1e-6`, a wide multiple of the error of
    /// the surface test and of the rounding of `o + t·d`.
    pub offset: f32,
    /// Unit shading normal (interpolated for meshes with vertex normals).
    pub n: Vec3,
    /// Unit geometric normal, on the same side as `n`'s surface orientation.
    pub ng: Vec3,
    /// Texture coordinates (mesh `vt`, or the sphere's parametrization), found only when
    /// the shader is textured.
    pub uv: Option<Vec2>,
    pub shader: ShaderId,
}

impl SurfacePoint {
    /// The origin for a ray leaving this point along `dir`: `p` lifted by `offset` along
    /// the geometric normal, to the side `dir` goes.
    pub fn spawn_origin(&self, dir: Vec3) -> Vec3 {
        self.p + self.ng * self.offset.copysign(self.ng.dot(dir))
    }
}

impl Scene {
    /// Loads a scene file.
    pub fn load(path: &Path) -> Result<Scene, LoadError> {
        let bytes = crate::input::read(path).map_err(|m| LoadError::file(path, m))?;
        let src = String::from_utf8(bytes).map_err(|_| LoadError::file(path, "is not UTF-8 text"))?;
        Scene::parse(&src, path)
    }

    /// Parses scene text; `path` names it in errors and anchors relative file names.
    ///
    /// The loader recurses once per nested group, so it runs on a thread of its own with
    /// a stack of [`LOADER_STACK`] bytes (reserved, committed only as used): enough for
    /// the deepest nesting the XML reader accepts.
    pub fn parse(src: &str, path: &Path) -> Result<Scene, LoadError> {
        let root = xml::parse(src).map_err(|(pos, msg)| LoadError::at(path, pos, msg))?;
        std::thread::scope(|s| {
            let loader = std::thread::Builder::new()
                .name("ray2-loader".to_string())
                .stack_size(LOADER_STACK)
                .spawn_scoped(s, || loader::Loader::new(path, src).scene(&root))
                .map_err(|e| LoadError::resource(path, format!("cannot start the loader thread: {e}")))?;
            loader.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    }

    /// The scene's fingerprint, in hex: SHA-256 over the digest of its XML and, for each
    /// file it read, the file's name (not its folder: a copy of the scene elsewhere is the
    /// same scene), its length and the XXH3-128 digest of each of its
    /// [`FINGERPRINT_CHUNK`]-byte pieces in order (hashed in parallel: a mesh of gigabytes
    /// in a fraction of the time of one stream, and without a second copy in memory;
    /// XXH3 rather than SHA-256 for the pieces, which only tell contents apart: the 4.2 GB
    /// of the 256 merged dragons took 1.5 s more with SHA-256, SHA-NI and all). Parts of one render and a BVH
    /// file carry it, so a merge can refuse parts of different scenes and a render a BVH
    /// file of another.
    pub fn fingerprint(&self) -> Result<String, LoadError> {
        use rayon::prelude::*;
        let mut h = Sha256::new();
        h.update(self.source_digest);
        for path in &self.inputs {
            // Every failure here is the machine's: the file was read once already.
            let (file, size) = crate::input::open(path).map_err(|m| LoadError::resource(path, m))?;
            h.update(path.file_name().unwrap_or_default().as_encoded_bytes());
            h.update(size.to_le_bytes());
            let digests = (0..size.div_ceil(FINGERPRINT_CHUNK))
                .into_par_iter()
                .map(|k| {
                    chunk_digest(
                        &file,
                        k * FINGERPRINT_CHUNK,
                        FINGERPRINT_CHUNK.min(size - k * FINGERPRINT_CHUNK),
                    )
                })
                .collect::<Result<Vec<_>, String>>()
                .map_err(|m| LoadError::resource(path, m))?;
            digests.iter().for_each(|d| h.update(d));
        }
        Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
    }

    /// `s = round(√n)` samples per axis for `<samples>n</samples>`, at least 1.
    pub fn samples_per_axis(n: u32) -> u32 {
        ((n as f64).sqrt().round() as u32).max(1)
    }

    /// The colour of a ray that hits nothing: the cubemap in direction `dir`, else the
    /// background colour.
    pub fn miss(&self, dir: Vec3) -> Rgb {
        match &self.environment {
            Some(env) => env.lookup(dir),
            None => self.background,
        }
    }

    /// Rebuilds position, normals and shader of `hit`, the same for every accelerator.
    /// The point is `ray.at(t)` and a triangle's geometric normal comes with the hit, so a
    /// flat-shaded, untextured mesh is shaded without reading its vertices. Texture
    /// coordinates are found only for a textured shader, their one reader (a sphere's cost
    /// an `atan2` and an `asin`).
    pub fn surface_point(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let prim = hit.prim as usize;
        let [u, v] = hit.uv;
        let p = ray.at(hit.t);
        let travel = ray.origin.abs().max_element() + (hit.t * ray.dir).abs().max_element();
        let offset = (1.0 + p.abs().max_element()) * ORIGIN_OFFSET + travel * ORIGIN_ROUNDING;
        let shader = self.shading[hit.geom as usize].of(prim);
        let textured = self.shaders[shader.0 as usize].texture.is_some();
        let (n, ng, uv) = match &self.geometry.shapes[hit.geom as usize] {
            Shape::Mesh(m) => {
                let ng = hit.ng.normalize_or_zero();
                (
                    m.interpolated_normal(prim, u, v).unwrap_or(ng),
                    ng,
                    textured.then(|| m.uv(prim, u, v)).flatten(),
                )
            }
            Shape::Instance(i) => {
                let t = &i.transform;
                let ng = t.normal(hit.ng);
                let n = i.mesh.interpolated_normal(prim, u, v).map_or(ng, |n| t.normal(n));
                (n, ng, textured.then(|| i.mesh.uv(prim, u, v)).flatten())
            }
            Shape::Spheres(s) => {
                let s = &s[prim];
                let on = s.object_normal(p);
                let n = s.transform.normal(on);
                (n, n, textured.then(|| Sphere::uv(on)))
            }
            Shape::Cylinders(c) => {
                let c = &c[prim];
                let n = c.normal(p);
                (n, n, None)
            }
        };
        SurfacePoint { p, offset, n, ng, uv, shader }
    }
}

/// The pieces a file is hashed in for [`Scene::fingerprint`]: 64 MiB.
pub const FINGERPRINT_CHUNK: u64 = 64 << 20;

/// The XXH3-128 digest of the `len` bytes of `file` from `offset`, read in 1 MiB pieces;
/// an error when they cannot all be read (the file changed since the scene was loaded).
fn chunk_digest(file: &std::fs::File, offset: u64, len: u64) -> Result<[u8; 16], String> {
    use std::os::unix::fs::FileExt;
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    let mut buffer =
        crate::memory::try_vec((1usize << 20).min(len as usize), 0u8, "hashing the scene's files")?;
    let mut at = 0;
    while at < len {
        let n = (len - at).min(buffer.len() as u64) as usize;
        file.read_exact_at(&mut buffer[..n], offset + at).map_err(|e| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => "changed while it was read".to_string(),
            _ => format!("cannot read: {}", crate::input::io_reason(&e)),
        })?;
        h.update(&buffer[..n]);
        at += n as u64;
    }
    Ok(h.digest128().to_le_bytes())
}
