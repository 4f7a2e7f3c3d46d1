//! The integrator: Whitted-style recursive tracing, parallel over image tiles (rayon).
//!
//! For an s×s grid, sample (i, j) of pixel (x, y) — y = 0 the bottom row — is at
//! `U = (x + (i + ½)/s)/W`, `V = (y + (j + ½)/s)/H`; the pixel is the samples' mean times
//! the exposure (docs/scene-format.md §7). A hit gathers, for every light with `n·l > 0`
//! that a shadow ray finds unoccluded, the shader's response to the light's irradiance, plus the
//! weighted radiance of the shader's continuation rays (mirror, refraction), traced one
//! level deeper.
//!
//! A row of a tile (up to 32 pixels) traces its camera rays and their shadow rays as
//! batches, which Embree answers as ray streams (a quarter less render time on the dragon).
//!
//! Scenes with a lens, an area light or a rough Metal draw random numbers from a
//! [`Sampler`] per pixel and eye sample: sample `k = i·s + j` takes its lens point from
//! dimension 0, its point on light `l` from dimension `1 + l` (at every depth) and a
//! rough reflection at depth `d` from dimension `1 + L + d` (`L` lights) and the
//! environment samples of a rough reflection at depth `d` from dimension
//! `1 + L + MAX_DEPTH + d`, each stratified over the pixel's `s²` samples.
//!
//! Glossy reflections of an environment map combine two estimators by multiple importance
//! sampling (Veach 1997, power heuristic with sample counts, `w_a = (n_a·p_a)²/Σ(n_k·p_k)²`):
//! the lobe's own sampled ray, whose radiance when it escapes to the environment is
//! weighted by `w = p_lobe²/(p_lobe² + (n·p_env)²)`, and `n` directions `ωe` drawn from
//! the environment's brightness ([`EnvSampling`]), each a shadow ray to infinity,
//! contributing `(1/n)·f·(n·ωe)·L(ωe)/p_env · (n·p_env)²/((n·p_env)² + p_lobe²)`. The
//! weights sum to 1 in every direction, so the sum is unbiased; each strategy carries
//! the directions it finds best (the lobe's peak, the map's lamps) and fireflies from
//! lamps that BRDF sampling rarely hits are gone. What a lobe's ray finds on a surface is
//! not weighted: only the environment has a second strategy.

use crate::accel::Accel;
use crate::environment::EnvSampling;
use crate::image::Image;
use crate::light::LightSample;
use crate::math::{Rgb, Vec2, Vec3};
use crate::ray::{Hit, Ray, T_MIN};
use crate::region::Region;
use crate::sampler::{power_heuristic, Sampler};
use crate::scene::{Scene, SurfacePoint};
use crate::shader::{Local, Shader};
use rayon::prelude::*;

/// A ray of depth greater than this returns black (primary rays have depth 1).
pub const MAX_DEPTH: u32 = 12;

/// The environment samples a glossy hit takes, as a square grid's side: 4×4 = 16 shadow
/// rays per hit. One sample leaves a studio map's lamps noisy where they fall outside the
/// lobe; 16 brought the relative RMSE of glossy metals at 16 spp from 0.94 to 0.36 for
/// 4.9× the render time (BENCHMARKS.md).
const ENV_SAMPLES_SIDE: u32 = 4;

/// The environment samples a glossy hit takes.
const ENV_SAMPLES: u32 = ENV_SAMPLES_SIDE * ENV_SAMPLES_SIDE;

/// Side of the square tiles traced in turn, and the most rows of a band traced in
/// parallel.
const TILE: u32 = 32;

/// At least this many bands per thread, so work-stealing can even out their costs.
const BANDS_PER_THREAD: u32 = 4;

/// Counts from one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// All rays traced: camera, secondary and shadow.
    pub rays: u64,
    /// Pixels whose value was NaN or infinite (written as black).
    pub non_finite: u64,
}

/// The shadow ray from `sp` towards a light along `wi` at `distance`: lifted off the
/// surface by [`SurfacePoint::spawn_origin`], ending at the light.
pub fn shadow_ray(sp: &SurfacePoint, wi: Vec3, distance: f32) -> Ray {
    let origin = sp.spawn_origin(wi);
    Ray { origin, dir: wi, t_min: T_MIN, t_max: distance - (origin - sp.p).length() }
}

/// Traces rays through one scene, counting them.
struct Tracer<'a, A: Accel + ?Sized> {
    scene: &'a Scene,
    accel: &'a A,
    /// Rays traced so far.
    traced: u64,
    /// The current row's buffers.
    row: Row<'a>,
    /// Whether the scene needs random numbers (a lens, an area light or a rough shader).
    random: bool,
    /// The current pixel's random numbers (used only when `random`).
    sampler: Sampler,
}

impl<'a, A: Accel + ?Sized> Tracer<'a, A> {
    /// The radiance arriving along `ray`, reflected at most down to `MAX_DEPTH`; `pdf` is
    /// the density of its direction when a glossy lobe drew it ([`Tracer::escaped`]).
    fn trace(&mut self, ray: &Ray, depth: u32, pdf: Option<f32>) -> Rgb {
        if depth > MAX_DEPTH {
            return Rgb::BLACK;
        }
        self.traced += 1;
        match self.accel.intersect(ray) {
            Some(hit) => self.shade(ray, &hit, depth),
            None => self.escaped(ray.dir, pdf),
        }
    }

    /// What a ray that hits nothing brings back along `dir`: the environment, weighted by
    /// the power heuristic `p²/(p² + (n·p_env(dir))²)` when a glossy lobe drew `dir` with
    /// density `p` and the environment is importance-sampled too (`n` =
    /// [`ENV_SAMPLES`]).
    fn escaped(&self, dir: Vec3, pdf: Option<f32>) -> Rgb {
        match (pdf, &self.scene.env_sampling) {
            (Some(p), Some(env)) => {
                self.scene.miss(dir) * power_heuristic(p, ENV_SAMPLES as f32 * env.pdf(dir))
            }
            _ => self.scene.miss(dir),
        }
    }

    /// The environment's light reflected by the glossy lobe at `sp`, estimated from
    /// `n` = [`ENV_SAMPLES`] directions `ωe` drawn from the environment's brightness:
    /// `(1/n)·Σ f·(n·ωe)·L(ωe)/p_env · (n·p_env)²/((n·p_env)² + p_lobe²)` over those a
    /// shadow ray to infinity finds open. The `n` points of a pixel's eye samples are
    /// stratified together (a grid `s·√n` wide).
    fn environment(
        &mut self,
        env: &EnvSampling,
        sp: &SurfacePoint,
        shader: &Shader,
        local: &Local,
        depth: u32,
    ) -> Rgb {
        let dimension = 1 + self.scene.lights.len() as u32 + MAX_DEPTH + depth;
        let n = ENV_SAMPLES as f32;
        let mut sum = Rgb::BLACK;
        for j in 0..ENV_SAMPLES {
            let u = self.sampler.stratified_of(dimension, j, ENV_SAMPLES_SIDE);
            let Some((wi, p_env)) = env.sample(u) else { continue };
            match shader.glossy(local, wi) {
                Some((f, p_lobe)) if !f.is_black() && self.visible(sp, wi, f32::INFINITY) => {
                    sum += f * self.scene.miss(wi) * (power_heuristic(n * p_env, p_lobe) / p_env);
                }
                _ => {}
            }
        }
        sum * (1.0 / n)
    }

    fn shade(&mut self, ray: &Ray, hit: &Hit, depth: u32) -> Rgb {
        let (sp, shader, local) = self.local(ray, hit, depth);
        let mut l = shader.emitted(&local);
        if shader.uses_lights() {
            for i in 0..self.scene.lights.len() {
                if let Some(s) = self.light_toward(&sp, i) {
                    if self.visible(&sp, s.wi, s.distance) {
                        l += shader.direct(&local, s.wi, s.irradiance);
                    }
                }
            }
        }
        self.continue_from(l, &sp, shader, &local, depth)
    }

    /// The surface point `ray` found, its shader and the shader's view of it.
    fn local(&mut self, ray: &Ray, hit: &Hit, depth: u32) -> (SurfacePoint, &'a Shader, Local<'a>) {
        let sp = self.scene.surface_point(ray, hit);
        let shader = &self.scene.shaders[sp.shader.0 as usize];
        let sample = if self.random && shader.samples_directions() {
            self.sampler.stratified(1 + (self.scene.lights.len() as u32) + depth)
        } else {
            Vec2::ZERO
        };
        let local =
            Local { n: sp.n, wo: -ray.dir.normalize(), uv: sp.uv, textures: &self.scene.textures, sample };
        (sp, shader, local)
    }

    /// Light `i` seen from `sp`, if it can light it (in front of the surface, not black);
    /// its shadow ray decides.
    fn light_toward(&mut self, sp: &SurfacePoint, i: usize) -> Option<LightSample> {
        let light = &self.scene.lights[i];
        let u = if light.is_area() { self.sampler.stratified(1 + i as u32) } else { Vec2::ZERO };
        let s = light.sample(sp.p, u);
        (sp.n.dot(s.wi) > 0.0 && !s.irradiance.is_black()).then_some(s)
    }

    /// `l` plus, for a shader that samples directions in an importance-sampled
    /// environment, the environment sample ([`Tracer::environment`]), plus the weighted
    /// radiance of the shader's continuation rays from `sp`, traced one level deeper,
    /// added in the shader's order.
    fn continue_from(
        &mut self,
        mut l: Rgb,
        sp: &SurfacePoint,
        shader: &Shader,
        local: &Local,
        depth: u32,
    ) -> Rgb {
        if let Some(env) =
            self.scene.env_sampling.as_ref().filter(|_| self.random && shader.samples_directions())
        {
            l += self.environment(env, sp, shader, local, depth);
        }
        shader.continuations(local, &mut |c| {
            if !c.weight.is_black() {
                let next = Ray::new(sp.spawn_origin(c.dir), c.dir);
                l += self.trace(&next, depth + 1, c.pdf) * c.weight;
            }
        });
        l
    }

    /// Whether nothing blocks the way from `sp` along `wi` for `distance`.
    fn visible(&mut self, sp: &SurfacePoint, wi: Vec3, distance: f32) -> bool {
        self.traced += 1;
        !self.accel.occluded(&shadow_ray(sp, wi, distance))
    }

    /// The value of pixel (x, y), y counted from the bottom, in a scene with random numbers
    /// (its sampler seeded per pixel).
    fn pixel(&mut self, x: u32, y: u32) -> Rgb {
        let s = self.scene.samples;
        self.sampler = Sampler::new(self.scene.seed, x, y, s);
        let mut sum = Rgb::BLACK;
        for k in 0..s * s {
            self.sampler.start(k);
            let lens = self.sampler.stratified(0);
            let (u, v) = self.sample_position(x, y, k);
            sum += self.trace(&self.scene.camera.ray_through_lens(u, v, lens), 1, None);
        }
        sum * (self.scene.exposure / (s * s) as f32)
    }

    /// The image position `(U, V)` of sample `k = i·s + j` of pixel (x, y).
    fn sample_position(&self, x: u32, y: u32, k: u32) -> (f32, f32) {
        let s = self.scene.samples;
        let (i, j) = (k / s, k % s);
        let u = (x as f32 + (i as f32 + 0.5) / s as f32) / self.scene.width as f32;
        let v = (y as f32 + (j as f32 + 0.5) / s as f32) / self.scene.height as f32;
        (u, v)
    }

    /// The values of pixels `x0..x1` of row `y` (counted from the bottom), into `out`.
    /// Without random numbers, their camera rays are traced together, then their hits
    /// shaded together with each light's shadow rays traced together
    /// ([`Accel::intersect_all`], [`Accel::occluded_all`]: Embree ray streams), the
    /// deeper rays one at a time; every value takes the same operations in the same
    /// order as traced one at a time ([`Tracer::trace`]), so images do not change. With
    /// random numbers, pixel by pixel ([`Tracer::pixel`]).
    fn row(&mut self, x0: u32, x1: u32, y: u32, out: &mut [Rgb]) {
        if self.random {
            for (x, c) in (x0..x1).zip(out) {
                *c = self.pixel(x, y);
            }
            return;
        }
        let n = self.scene.samples * self.scene.samples;
        self.row.rays.clear();
        for x in x0..x1 {
            for k in 0..n {
                let (u, v) = self.sample_position(x, y, k);
                self.row.rays.push(self.scene.camera.ray(u, v));
            }
        }
        let mut b = std::mem::take(&mut self.row);
        b.hits.resize(b.rays.len(), None);
        self.accel.intersect_all(&b.rays, &mut b.hits);
        self.traced += b.rays.len() as u64;
        self.shade_all(&mut b);
        for (p, c) in out.iter_mut().enumerate() {
            let sum =
                b.colors[p * n as usize..(p + 1) * n as usize].iter().fold(Rgb::BLACK, |sum, &c| sum + c);
            *c = sum * (self.scene.exposure / n as f32);
        }
        self.row = b;
    }

    /// Shades the hits of a row's camera rays as [`Tracer::shade`] does, each light's shadow
    /// rays traced together as one stream, into `b.colors`.
    fn shade_all(&mut self, b: &mut Row<'a>) {
        b.colors.clear();
        b.points.clear();
        for (ray, hit) in b.rays.iter().zip(&b.hits) {
            let (color, point) = match hit {
                Some(hit) => {
                    let (sp, shader, local) = self.local(ray, hit, 1);
                    (shader.emitted(&local), Some((sp, shader, local)))
                }
                None => (self.scene.miss(ray.dir), None),
            };
            b.colors.push(color);
            b.points.push(point);
        }
        for i in 0..self.scene.lights.len() {
            b.shadows.clear();
            b.lit.clear();
            for (q, point) in b.points.iter().enumerate() {
                let Some((sp, _, _)) = point.as_ref().filter(|(_, shader, _)| shader.uses_lights()) else {
                    continue;
                };
                if let Some(s) = self.light_toward(sp, i) {
                    b.shadows.push(shadow_ray(sp, s.wi, s.distance));
                    b.lit.push((q, s));
                }
            }
            b.blocked.resize(b.shadows.len(), false);
            self.accel.occluded_all(&b.shadows, &mut b.blocked);
            self.traced += b.shadows.len() as u64;
            for (&(q, s), _) in b.lit.iter().zip(&b.blocked).filter(|(_, &blocked)| !blocked) {
                if let Some((_, shader, local)) = &b.points[q] {
                    b.colors[q] += shader.direct(local, s.wi, s.irradiance);
                }
            }
        }
        for (color, point) in b.colors.iter_mut().zip(&b.points) {
            if let Some((sp, shader, local)) = point {
                *color = self.continue_from(*color, sp, shader, local, 1);
            }
        }
    }
}

/// A row's camera rays, their hits and shading, kept between rows (no allocation per row).
#[derive(Default)]
struct Row<'a> {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    colors: Vec<Rgb>,
    points: Vec<Option<(SurfacePoint, &'a Shader, Local<'a>)>>,
    /// One light's shadow rays, which camera ray and light sample each belongs to, and
    /// whether it was blocked.
    shadows: Vec<Ray>,
    lit: Vec<(usize, LightSample)>,
    blocked: Vec<bool>,
}

/// Renders `scene` through `accel`. `progress` is called with the number of pixels of
/// each finished tile, from any thread. Fails only when the image's memory cannot be had.
pub fn render<A: Accel + ?Sized>(
    scene: &Scene,
    accel: &A,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Image, RenderStats), String> {
    render_region(scene, accel, Region::full(scene.width, scene.height), progress)
}

/// Renders the pixels of `region` (within the scene's image) into an image of the
/// region's size. Every pixel is computed from its global coordinates with its own
/// random numbers, so the parts of an image are bit-identical to the same pixels of a
/// whole render, for any split and thread count.
///
/// The region is split into bands of rows, one parallel task each, written in place:
/// `TILE` rows, fewer when needed for `BANDS_PER_THREAD` bands per thread. A band is
/// traced tile by tile (`TILE` pixels wide), so neighbouring rays stay coherent.
pub fn render_region<A: Accel + ?Sized>(
    scene: &Scene,
    accel: &A,
    region: Region,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Image, RenderStats), String> {
    let (w, h) = (region.width(), region.height());
    let random = scene.camera.has_lens()
        || scene.lights.iter().any(|l| l.is_area())
        || scene.shaders.iter().any(|s| s.samples_directions());
    let threads = rayon::current_num_threads() as u32;
    let band_rows = (h / (BANDS_PER_THREAD * threads)).clamp(1, TILE);
    let mut image = Image::try_new(w, h)?;
    let stats = image
        .pixels
        .par_chunks_mut((w * band_rows) as usize)
        .enumerate()
        .map(|(band, pixels)| {
            let mut tracer = Tracer {
                scene,
                accel,
                traced: 0,
                row: Row::default(),
                random,
                sampler: Sampler::new(0, 0, 0, 1),
            };
            let mut non_finite = 0;
            let row0 = band as u32 * band_rows;
            let rows = pixels.len() as u32 / w;
            for x0 in (0..w).step_by(TILE as usize) {
                let x1 = (x0 + TILE).min(w);
                for row in 0..rows {
                    let y = scene.height - 1 - (region.y0 + row0 + row);
                    let out = &mut pixels[(row * w + x0) as usize..(row * w + x1) as usize];
                    tracer.row(region.x0 + x0, region.x0 + x1, y, out);
                    for c in out.iter_mut().filter(|c| !c.is_finite()) {
                        non_finite += 1;
                        *c = Rgb::BLACK;
                    }
                }
                progress(u64::from((x1 - x0) * rows));
            }
            RenderStats { rays: tracer.traced, non_finite }
        })
        .reduce(RenderStats::default, |a, b| RenderStats {
            rays: a.rays + b.rays,
            non_finite: a.non_finite + b.non_finite,
        });
    Ok((image, stats))
}
