//! The integrator: Whitted-style recursive tracing, parallel over image tiles (rayon).
//!
//! For an s×s grid, sample (i, j) of pixel (x, y) — y = 0 the bottom row — is at
//! `U = (x + (i + ½)/s)/W`, `V = (y + (j + ½)/s)/H`; the pixel is the samples' mean times
//! the exposure (spec §7). A hit gathers, for every light with `n·l > 0` that a shadow
//! ray finds unoccluded, the shader's response to the light's irradiance, plus the
//! weighted radiance of the shader's continuation rays (mirror, refraction), traced one
//! level deeper.
//!
//! Scenes with a lens, an area light or a rough Metal draw random numbers from a
//! [`Sampler`] per pixel and eye sample: sample `k = i·s + j` takes its lens point from
//! dimension 0, its point on light `l` from dimension `1 + l` (at every depth) and a
//! rough reflection at depth `d` from dimension `1 + L + d` (`L` lights), each stratified
//! over the pixel's `s²` samples.

use crate::accel::Accel;
use crate::image::Image;
use crate::math::{Rgb, Vec2, Vec3};
use crate::ray::{Hit, Ray, T_MIN};
use crate::region::Region;
use crate::sampler::Sampler;
use crate::scene::{Scene, SurfacePoint};
use crate::shader::Local;
use rayon::prelude::*;

/// A ray of depth greater than this returns black (primary rays have depth 1).
pub const MAX_DEPTH: u32 = 12;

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
    rays: u64,
    /// Whether the scene needs random numbers (a lens or an area light).
    random: bool,
    /// The current pixel's random numbers (used only when `random`).
    sampler: Sampler,
}

impl<A: Accel + ?Sized> Tracer<'_, A> {
    /// The radiance arriving along `ray`, reflected at most down to `MAX_DEPTH`.
    fn trace(&mut self, ray: &Ray, depth: u32) -> Rgb {
        if depth > MAX_DEPTH {
            return Rgb::BLACK;
        }
        self.rays += 1;
        match self.accel.intersect(ray) {
            Some(hit) => self.shade(ray, &hit, depth),
            None => self.scene.miss(ray.dir),
        }
    }

    fn shade(&mut self, ray: &Ray, hit: &Hit, depth: u32) -> Rgb {
        let sp = self.scene.surface_point(ray, hit);
        let shader = &self.scene.shaders[sp.shader.0 as usize];
        let sample = if self.random && shader.samples_directions() {
            self.sampler.stratified(1 + (self.scene.lights.len() as u32) + depth)
        } else {
            Vec2::ZERO
        };
        let local =
            Local { n: sp.n, wo: -ray.dir.normalize(), uv: sp.uv, textures: &self.scene.textures, sample };
        let mut l = shader.emitted(&local);
        if shader.uses_lights() {
            for (i, light) in self.scene.lights.iter().enumerate() {
                let u = if light.is_area() { self.sampler.stratified(1 + i as u32) } else { Vec2::ZERO };
                let s = light.sample(sp.p, u);
                if sp.n.dot(s.wi) > 0.0 && !s.irradiance.is_black() && self.visible(&sp, s.wi, s.distance) {
                    l += shader.direct(&local, s.wi, s.irradiance);
                }
            }
        }
        shader.continuations(&local, &mut |c| {
            if !c.weight.is_black() {
                let next = Ray::new(sp.spawn_origin(c.dir), c.dir);
                l += self.trace(&next, depth + 1) * c.weight;
            }
        });
        l
    }

    /// Whether nothing blocks the way from `sp` along `wi` for `distance`.
    fn visible(&mut self, sp: &SurfacePoint, wi: Vec3, distance: f32) -> bool {
        self.rays += 1;
        !self.accel.occluded(&shadow_ray(sp, wi, distance))
    }

    /// The value of pixel (x, y), y counted from the bottom.
    fn pixel(&mut self, x: u32, y: u32) -> Rgb {
        let s = self.scene.samples;
        let (w, h) = (self.scene.width as f32, self.scene.height as f32);
        let mut sum = Rgb::BLACK;
        if self.random {
            self.sampler = Sampler::new(x, y, s);
        }
        for i in 0..s {
            for j in 0..s {
                let u = (x as f32 + (i as f32 + 0.5) / s as f32) / w;
                let v = (y as f32 + (j as f32 + 0.5) / s as f32) / h;
                let ray = if self.random {
                    self.sampler.start(i * s + j);
                    let lens = self.sampler.stratified(0);
                    self.scene.camera.ray_through_lens(u, v, lens)
                } else {
                    self.scene.camera.ray(u, v)
                };
                sum += self.trace(&ray, 1);
            }
        }
        sum * (self.scene.exposure / (s * s) as f32)
    }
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
            let mut tracer = Tracer { scene, accel, rays: 0, random, sampler: Sampler::new(0, 0, 1) };
            let mut non_finite = 0;
            let row0 = band as u32 * band_rows;
            let rows = pixels.len() as u32 / w;
            for x0 in (0..w).step_by(TILE as usize) {
                let x1 = (x0 + TILE).min(w);
                for row in 0..rows {
                    for x in x0..x1 {
                        let y = region.y0 + row0 + row;
                        let mut c = tracer.pixel(region.x0 + x, scene.height - 1 - y);
                        if !c.is_finite() {
                            non_finite += 1;
                            c = Rgb::BLACK;
                        }
                        pixels[(row * w + x) as usize] = c;
                    }
                }
                progress(u64::from((x1 - x0) * rows));
            }
            RenderStats { rays: tracer.rays, non_finite }
        })
        .reduce(RenderStats::default, |a, b| RenderStats {
            rays: a.rays + b.rays,
            non_finite: a.non_finite + b.non_finite,
        });
    Ok((image, stats))
}
