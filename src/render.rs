//! The integrator: Whitted-style recursive tracing, parallel over image tiles (rayon).
//!
//! For an s×s grid, sample (i, j) of pixel (x, y) — y = 0 the bottom row — is at
//! `U = (x + (i + ½)/s)/W`, `V = (y + (j + ½)/s)/H`; the pixel is the samples' mean times
//! the exposure (docs/scene-format.md §7). A hit gathers, for every light with `n·l > 0`
//! that a shadow ray finds unoccluded, the shader's response to the light's irradiance,
//! plus the weighted radiance of the shader's continuation rays (mirror, refraction,
//! glossy), traced one level deeper.
//!
//! One path for every scene: a block of a tile (up to 32 × 4 pixels) traces all its eye
//! samples' camera rays together, then each light's shadow rays together, which Embree
//! answers as ray streams and the BVH in packets (`Tracer::radiance`); a hit's
//! continuation rays are the next depth,
//! traced the same way, depth first.
//!
//! Scenes with a lens, an area light or a rough Metal draw random numbers from a
//! [`Sampler`] per eye sample, one dimension after the other in the order the path asks
//! for them: the lens point, then at each hit its glossy direction, each area light's
//! point (lights in order) and the environment samples, then its continuations'. Each
//! dimension is stratified over the pixel's `s²` eye samples.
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
use crate::environment::{EnvSampling, Environment, MapPoint};
use crate::image::Image;
use crate::light::LightSample;
use crate::math::{Rgb, Vec2, Vec3};
use crate::ray::{Hit, Ray, T_MIN};
use crate::region::Region;
use crate::sampler::{balance, power_heuristic, Sampler, Strata};
use crate::scene::{Scene, SurfacePoint};
use crate::shader::{Continuation, Drawn, Local, Shader};
use arrayvec::ArrayVec;
use rayon::prelude::*;

/// A ray of depth greater than this returns black (primary rays have depth 1).
pub const MAX_DEPTH: u32 = 12;

/// The depth from which the path tracer's BSDF directions play Russian roulette (the
/// camera ray is depth 1: from the third bounce on).
const ROULETTE_DEPTH: usize = 3;

/// The environment samples a glossy hit takes, as a square grid's side: 4×4 = 16 shadow
/// rays per hit. One sample leaves a studio map's lamps noisy where they fall outside the
/// lobe; 16 cut the noise of glossy metals at 16 spp by more than they cost in render time
/// (figures in BENCHMARKS.md, "Glossy HDR reflections").
const ENV_SAMPLES_SIDE: u32 = 4;

/// The environment samples a glossy hit takes.
const ENV_SAMPLES: u32 = ENV_SAMPLES_SIDE * ENV_SAMPLES_SIDE;

/// Side of the square tiles traced in turn, and the most rows of a band traced in
/// parallel.
const TILE: u32 = 32;

/// The most eye samples traced together (32 pixels at up to 16 × 16 samples): the
/// buffers of a batch take some 300 bytes per sample, whatever the scene's sample count.
const BATCH: usize = 8192;

/// The rays whose escapes are located together ([`Tracer::locate_escapes`]): enough reads
/// in flight to hide the memory's latency, few enough that their lines stay cached until
/// they are read (8, 32 and 128 measured alike on dragon-path).
pub const ESCAPES_AHEAD: usize = 32;

/// At least this many bands per thread, so work-stealing can even out their costs (16
/// rather than 4: 4 % off two-boxes-1light, whose upper half is sky, 20 alternating runs).
const BANDS_PER_THREAD: u32 = 16;

/// The rows of a block: traced together, as one batch.
const GROUP: u32 = 4;

/// The columns of a block's strip ([`Block::order`]).
const STRIP: u32 = 8;

/// Pixels `x` of rows `rows` (counted from the image's top) of one tile: at most
/// [`TILE`] × [`GROUP`].
struct Block {
    x: std::ops::Range<u32>,
    rows: std::ops::Range<u32>,
}

impl Block {
    /// Its pixels `(x, y)` (`y` counted from the bottom of an image `height` rows high) in
    /// the order they are traced: strips of [`STRIP`] columns, row by row within a strip,
    /// so that consecutive rays (the BVH's packets of 32: an 8 × 4 patch at one sample a
    /// pixel) cover a compact part of the image.
    fn order(&self, height: u32) -> ArrayVec<(u32, u32), { (TILE * GROUP) as usize }> {
        let rows = self.rows.clone();
        self.x
            .clone()
            .step_by(STRIP as usize)
            .flat_map(|x0| {
                rows.clone()
                    .flat_map(move |r| (x0..(x0 + STRIP).min(self.x.end)).map(move |x| (x, height - 1 - r)))
            })
            .collect()
    }
}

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

/// Eye sample `k = i·s + j` of the `p`-th pixel of a block, stepped through the block's
/// samples in order without a division.
struct EyeSample {
    p: usize,
    i: u32,
    j: u32,
}

impl EyeSample {
    /// The `g`-th eye sample of the block, `s×s` samples a pixel.
    fn of(g: usize, s: u32) -> EyeSample {
        let n = (s * s) as usize;
        let k = (g % n) as u32;
        EyeSample { p: g / n, i: k / s, j: k % s }
    }

    /// Its index `k` in its pixel.
    fn k(&self, s: u32) -> u32 {
        self.i * s + self.j
    }

    /// The next eye sample.
    fn step(&mut self, s: u32) {
        self.j += 1;
        if self.j == s {
            (self.i, self.j) = (self.i + 1, 0);
            if self.i == s {
                (self.p, self.i) = (self.p + 1, 0);
            }
        }
    }
}

/// Traces rays through one scene, counting them.
struct Tracer<'a, A: Accel + ?Sized> {
    scene: &'a Scene,
    accel: &'a A,
    /// Rays traced so far.
    traced: u64,
    /// Whether the scene needs random numbers (a lens, an area light or a rough shader).
    random: bool,
    /// The random numbers of the current batch's eye samples, one sampler each (filled only
    /// when `random`).
    samplers: Vec<Sampler>,
    /// `(i + ½)/s` for `i` in `0..s`: where sample row or column `i` sits in its pixel.
    offsets: Vec<f32>,
    /// The strata of a pixel's eye samples taking one point each, and
    /// [`ENV_SAMPLES`] each (a glossy hit's environment samples).
    strata: Strata,
    env_strata: Strata,
}

/// The rays of one depth traced together, and what they found.
#[derive(Default)]
struct Level<'a> {
    rays: Vec<Ray>,
    /// For each ray: the eye sample it serves (its sampler), how its direction was drawn
    /// ([`Drawn`]: what the light it finds is weighed against), and whether it brings back
    /// only what it finds emitted ([`Continuation::emission_only`]).
    paths: Vec<(usize, Drawn, bool)>,
    hits: Vec<Option<Hit>>,
    /// What each ray brings back (the result).
    colors: Vec<Rgb>,
    points: Vec<Option<(SurfacePoint, &'a Shader, Local<'a>)>>,
    /// Shadow rays traced together, which ray each shades and what it brings if open
    /// (a light's sample, or an environment sample's weighted radiance), and whether it
    /// was blocked.
    shadows: Vec<Ray>,
    lit: Vec<(usize, LightSample)>,
    open: Vec<Rgb>,
    blocked: Vec<bool>,
    /// One hit's continuation rays.
    continuations: Vec<Continuation>,
    /// Where a group of the rays meets the environment map ([`Tracer::locate_escapes`]).
    escapes: Vec<Option<MapPoint>>,
    /// For each ray gathered into the next depth: the hit it continues and its weight.
    owners: Vec<(usize, Rgb)>,
}

impl<'a, A: Accel + ?Sized> Tracer<'a, A> {
    /// What a ray that hits nothing brings back along `dir` (`at`: where it meets the
    /// environment map, if there is one): the environment, weighted, when the environment
    /// is importance-sampled too, by the power heuristic `p²/(p² + (n·p_env(dir))²)` when a
    /// glossy lobe drew `dir` with density `p` (`n` = [`ENV_SAMPLES`]), or by the balance
    /// heuristic `p/(p + p_env(dir))` when a 2018 BSDF did (against the environment's one
    /// sample).
    fn escaped(&self, dir: Vec3, at: Option<&MapPoint>, drawn: Drawn) -> Rgb {
        let Some((env, at)) = self.scene.environment.as_ref().zip(at) else { return self.scene.miss(dir) };
        let radiance = env.radiance(at);
        match (drawn, &self.scene.env_sampling) {
            (Drawn::Balance(p), Some(s)) => radiance * balance(p, s.pdf_at(at)),
            (Drawn::Power(p), Some(s)) => radiance * power_heuristic(p, ENV_SAMPLES as f32 * s.pdf_at(at)),
            _ => radiance,
        }
    }

    /// Where the rays `range` of `b` that hit nothing meet the environment map, into
    /// `b.escapes` (one entry per ray; `None` for a hit or when there is no map), with the
    /// texels and the density their [`Tracer::escaped`] reads asked for: each is a
    /// scattered place in megabytes of map, and asking for a group's at a time lets the
    /// memory serve them together rather than one after the other (BENCHMARKS.md, "Path
    /// tracer against Mitsuba 3").
    fn locate_escapes(&self, b: &mut Level, range: std::ops::Range<usize>) {
        b.escapes.clear();
        let env = self.scene.environment.as_ref();
        for k in range {
            let at = env.filter(|_| b.hits[k].is_none()).map(|env| {
                let at = env.locate(b.rays[k].dir);
                env.prefetch(&at);
                if let (Some(s), Drawn::Balance(_) | Drawn::Power(_)) =
                    (&self.scene.env_sampling, b.paths[k].1)
                {
                    s.prefetch(&at);
                }
                at
            });
            b.escapes.push(at);
        }
    }

    /// The values of `pixels` (`(x, y)`, `y` counted from the bottom), into `out` (as
    /// long): their eye samples' camera rays as depth 1 ([`Tracer::radiance`]), at most
    /// [`BATCH`] at a time, each pixel the sum of its samples in order times
    /// `exposure / s²`.
    ///
    /// `levels` holds one [`Level`] per depth, kept between blocks so that a block
    /// allocates nothing once they have grown.
    fn block(&mut self, levels: &mut [Level<'a>], pixels: &[(u32, u32)], out: &mut [Rgb]) {
        let s = self.scene.samples;
        let n = (s * s) as usize;
        out.fill(Rgb::BLACK);
        let total = pixels.len() * n;
        for first in (0..total).step_by(BATCH) {
            let b = &mut levels[0];
            b.rays.clear();
            b.paths.clear();
            self.samplers.clear();
            let mut at = EyeSample::of(first, s);
            for _ in first..(first + BATCH).min(total) {
                let (x, y) = pixels[at.p];
                let ray = if self.random {
                    let mut sampler = Sampler::new(self.scene.seed, x, y, self.strata);
                    sampler.start(at.k(s));
                    let (u, v) = if self.scene.jittered {
                        // The sampler's first dimension: the pixel's strata, jittered.
                        let p = sampler.next_2d();
                        let (w, h) = (self.scene.width as f32, self.scene.height as f32);
                        ((x as f32 + p.x) / w, (y as f32 + p.y) / h)
                    } else {
                        self.sample_position(&at, x, y)
                    };
                    let lens = if self.scene.camera.has_lens() {
                        sampler.next_2d()
                    } else {
                        sampler.skip_2d();
                        Vec2::ZERO
                    };
                    self.samplers.push(sampler);
                    self.scene.camera.ray_through_lens(u, v, lens)
                } else {
                    let (u, v) = self.sample_position(&at, x, y);
                    self.scene.camera.ray(u, v)
                };
                b.paths.push((b.rays.len(), Drawn::Alone, false));
                b.rays.push(ray);
                at.step(s);
            }
            self.radiance(levels);
            let mut at = EyeSample::of(first, s);
            for &c in &levels[0].colors {
                out[at.p] += c;
                at.step(s);
            }
        }
        for c in out.iter_mut() {
            *c = *c * (self.scene.exposure / n as f32);
        }
    }

    /// The image position `(U, V)` of eye sample `at` of pixel `(x, y)`:
    /// `((x + (i + ½)/s)/W, (y + (j + ½)/s)/H)`.
    fn sample_position(&self, at: &EyeSample, x: u32, y: u32) -> (f32, f32) {
        let offset = |i: u32| self.offsets[i as usize];
        let u = (x as f32 + offset(at.i)) / self.scene.width as f32;
        let v = (y as f32 + offset(at.j)) / self.scene.height as f32;
        (u, v)
    }

    /// The radiance arriving along each ray of `levels[0]` (its `rays` and `paths`), into
    /// its `colors`; the deeper levels are the next depths' (none beyond [`MAX_DEPTH`],
    /// where a continuation returns black). The rays' hits are
    /// found together; each hit takes what it emits, then each light's light (the shadow
    /// rays of one light traced together, lights in order), then for a glossy shader in
    /// an importance-sampled environment the environment's ([`Tracer::environment`]),
    /// then its shader's continuation rays, in the shader's order, each weighted: all
    /// hits' continuations traced together as the next depth (in batches that never split
    /// an eye sample's). A ray's value takes the same operations in the same order
    /// whatever rays share its depth, so the parts of an image equal the whole's.
    fn radiance(&mut self, levels: &mut [Level<'a>]) {
        let (b, deeper) = levels.split_first_mut().expect("a level per depth");
        let depth = MAX_DEPTH as usize - deeper.len();
        b.colors.clear();
        b.points.clear();
        b.hits.clear();
        b.hits.resize(b.rays.len(), None);
        self.accel.intersect_all(&b.rays, &mut b.hits);
        self.traced += b.rays.len() as u64;
        for r in 0..b.rays.len() {
            if r % ESCAPES_AHEAD == 0 {
                self.locate_escapes(b, r..(r + ESCAPES_AHEAD).min(b.rays.len()));
            }
            let (ray, hit, (q, drawn, emission_only)) = (&b.rays[r], &b.hits[r], b.paths[r]);
            let (color, point) = match hit {
                Some(hit) => {
                    let (sp, shader, local) = self.local(q, ray, hit);
                    let point = (!emission_only).then_some((sp, shader, local));
                    // A 2018 BSDF's direction that finds an emitter: the balance heuristic
                    // against the emitter's light sample.
                    let weight = match (drawn, shader.emission_pdf(&local, hit.t * ray.dir.length())) {
                        (Drawn::Balance(p), Some(p_light)) => balance(p, p_light),
                        _ => 1.0,
                    };
                    (shader.emitted(&local) * weight, point)
                }
                None => (self.escaped(ray.dir, b.escapes[r % ESCAPES_AHEAD].as_ref(), drawn), None),
            };
            b.colors.push(color);
            b.points.push(point);
        }
        for i in 0..self.scene.lights.len() {
            b.shadows.clear();
            b.lit.clear();
            for (r, point) in b.points.iter().enumerate() {
                let Some((sp, _, _)) = point.as_ref().filter(|(_, shader, _)| shader.uses_lights()) else {
                    continue;
                };
                if let Some(s) = self.light_toward(b.paths[r].0, sp, i) {
                    b.shadows.push(shadow_ray(sp, s.wi, s.distance));
                    b.lit.push((r, s));
                }
            }
            self.occluded(b);
            for (&(r, s), _) in b.lit.iter().zip(&b.blocked).filter(|(_, &blocked)| !blocked) {
                if let Some((_, shader, local)) = &b.points[r] {
                    b.colors[r] += shader.direct(local, s.wi, s.irradiance) * shader.light_weight(local, &s);
                }
            }
        }
        let sampled = self.scene.env_sampling.as_ref().zip(self.scene.environment.as_ref());
        if let Some((sampling, env)) = sampled.filter(|_| self.random) {
            self.environment(sampling, env, b);
        }
        // The hits' continuation rays are gathered into the next depth and traced
        // together, at most about `BATCH` at a time: a batch is traced before another
        // eye sample's rays join it, so each eye sample's rays of one depth are always
        // traced together (its random numbers go in the same order whatever shares
        // the batch: the parts of an image equal the whole). (`deeper[0]` and `owners`
        // are empty here: each gathering ends in `trace_continuations`.)
        for r in 0..b.points.len() {
            let q = b.paths[r].0;
            if r > 0 && q != b.paths[r - 1].0 && deeper.first().is_some_and(|n| n.rays.len() >= BATCH) {
                self.trace_continuations(b, deeper);
            }
            let Some((sp, shader, local)) = &b.points[r] else { continue };
            // Beyond MAX_DEPTH the next depth returns black: nothing to trace.
            let Some(next) = deeper.first_mut() else { continue };
            b.continuations.clear();
            shader.continuations(local, &mut b.continuations);
            // Russian roulette from the path tracer's `ROULETTE_DEPTH`-th bounce on: a
            // direction a 2018 BSDF drew goes on with probability `s = min(1, max weight)`,
            // weighted `1/s` (its mean unchanged).
            b.continuations.retain_mut(|c| {
                if c.weight.is_black() {
                    return false;
                }
                let roulette =
                    depth >= ROULETTE_DEPTH && !c.emission_only && matches!(c.drawn, Drawn::Balance(_));
                let survive = c.weight.max_channel().min(1.0);
                if !roulette || survive >= 1.0 {
                    return true;
                }
                let alive = self.samplers[q].next_2d().x < survive;
                c.weight = c.weight * (1.0 / survive);
                alive
            });
            for c in &b.continuations {
                next.rays.push(Ray::new(sp.spawn_origin(c.dir), c.dir));
                next.paths.push((q, c.drawn, c.emission_only));
                b.owners.push((r, c.weight));
            }
        }
        self.trace_continuations(b, deeper);
    }

    /// Traces the continuation rays gathered in `deeper[0]` (none when `deeper` is empty)
    /// and adds what each brings back, times its weight, to the colour of the hit it
    /// continues; leaves the gathering empty.
    fn trace_continuations(&mut self, b: &mut Level<'a>, deeper: &mut [Level<'a>]) {
        let Some(next) = deeper.first_mut() else { return };
        if !next.rays.is_empty() {
            self.radiance(deeper);
            for (&(r, weight), &l) in b.owners.iter().zip(&deeper[0].colors) {
                b.colors[r] += l * weight;
            }
            deeper[0].rays.clear();
            deeper[0].paths.clear();
        }
        b.owners.clear();
    }

    /// The environment's light reflected by the glossy lobes of `b`'s hits (and by 2018
    /// BSDFs, whose lobe density is 0: plain light sampling), added to their colours: per
    /// hit, `(1/n)·Σ f·(n·ωe)·L(ωe)/p_env · (n·p_env)²/((n·p_env)² + p_lobe²)` over
    /// `n` = [`ENV_SAMPLES`] (1 for a 2018 BSDF) directions `ωe` drawn from the environment's brightness
    /// that a shadow ray to infinity finds open (a hit's shadow rays traced together). The
    /// `n` points of one hit take one dimension of its sampler, stratified over its
    /// pixel's eye samples (a grid `s·√n` wide).
    fn environment(&mut self, sampling: &EnvSampling, env: &Environment, b: &mut Level<'a>) {
        for r in 0..b.points.len() {
            b.shadows.clear();
            b.open.clear();
            let Some((sp, shader, local)) = b.points[r].as_ref().filter(|(_, s, _)| s.lit_by_environment())
            else {
                continue;
            };
            // A shader without a glossy lobe (a 2018 BSDF under light sampling) takes one,
            // as does a 2018 BSDF under MIS (weighed by the balance heuristic).
            let balanced = shader.balanced();
            let strata =
                if shader.samples_directions() && !balanced { &self.env_strata } else { &self.strata };
            let n = strata.points() as f32;
            let sampler = &mut self.samplers[b.paths[r].0];
            let dimension = sampler.next_dimension();
            for j in 0..strata.points() {
                let u = sampler.stratified_of(strata, dimension, j);
                let Some(drawn) = sampling.sample(u) else { continue };
                let (wi, p_env) = (drawn.wi, drawn.pdf);
                match shader.glossy(local, wi) {
                    Some((f, p_lobe)) if !f.is_black() => {
                        b.shadows.push(shadow_ray(sp, wi, f32::INFINITY));
                        let weight = if balanced {
                            balance(p_env, p_lobe)
                        } else {
                            power_heuristic(n * p_env, p_lobe)
                        };
                        b.open.push(f * env.radiance(&drawn.at) * (weight / p_env));
                    }
                    _ => {}
                }
            }
            self.occluded(b);
            let open = b.open.iter().zip(&b.blocked).filter(|(_, &blocked)| !blocked);
            let sum = open.fold(Rgb::BLACK, |sum, (&radiance, _)| sum + radiance);
            b.colors[r] += sum * (1.0 / n);
        }
    }

    /// Traces `b`'s shadow rays together into `b.blocked`.
    fn occluded(&mut self, b: &mut Level) {
        b.blocked.clear();
        b.blocked.resize(b.shadows.len(), false);
        self.accel.occluded_all(&b.shadows, &mut b.blocked);
        self.traced += b.shadows.len() as u64;
    }

    /// The surface point `ray` (serving eye sample `q`) found, its shader and the
    /// shader's view of it; a shader that samples directions takes the sample's next
    /// random point.
    fn local(&mut self, q: usize, ray: &Ray, hit: &Hit) -> (SurfacePoint, &'a Shader, Local<'a>) {
        let sp = self.scene.surface_point(ray, hit);
        let shader = &self.scene.shaders[sp.shader.0 as usize];
        let sample =
            if self.random && shader.samples_directions() { self.samplers[q].next_2d() } else { Vec2::ZERO };
        let local =
            Local { n: sp.n, wo: -ray.dir.normalize(), uv: sp.uv, textures: &self.scene.textures, sample };
        (sp, shader, local)
    }

    /// Light `i` seen from `sp` (for eye sample `q`: an area light takes its next random
    /// point), if it can light it (in front of the surface, not black); its shadow ray
    /// decides.
    fn light_toward(&mut self, q: usize, sp: &SurfacePoint, i: usize) -> Option<LightSample> {
        let light = &self.scene.lights[i];
        let u = if light.is_area() { self.samplers[q].next_2d() } else { Vec2::ZERO };
        let s = light.sample(sp.p, u);
        (sp.n.dot(s.wi) > 0.0 && !s.irradiance.is_black()).then_some(s)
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
/// traced tile by tile (`TILE` pixels wide, aligned to the image's tiles), so neighbouring
/// rays stay coherent, in blocks of [`GROUP`] rows ([`Block`]) that are always traced
/// whole, as one batch: the BVH's packets (whose answers at ties may depend on the rays
/// they go with) are the same in a part as in the whole render.
pub fn render_region<A: Accel + ?Sized>(
    scene: &Scene,
    accel: &A,
    region: Region,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Image, RenderStats), String> {
    let (w, h) = (region.width(), region.height());
    let random = scene.camera.has_lens()
        || scene.lights.iter().any(|l| l.is_area())
        || scene.shaders.iter().any(|s| s.samples_directions())
        || scene.env_sampling.is_some();
    let threads = rayon::current_num_threads() as u32;
    let band_rows = (h / (BANDS_PER_THREAD * threads)).clamp(1, TILE).next_multiple_of(GROUP);
    let mut image = Image::try_new(w, h)?;
    // Bands between the image's multiples of `band_rows` (so that no block straddles two),
    // as (first row in the region, its pixels).
    let mut bands = crate::memory::try_with_capacity(h.div_ceil(band_rows) as usize + 1, "the bands")?;
    let (mut rest, mut row) = (&mut image.pixels[..], 0);
    while row < h {
        let end = ((region.y0 + row) / band_rows + 1) * band_rows - region.y0;
        let (band, tail) = rest.split_at_mut((end.min(h) - row) as usize * w as usize);
        bands.push((row, band));
        (rest, row) = (tail, end);
    }
    let stats = bands
        .into_par_iter()
        .map(|(row0, pixels)| {
            let s = scene.samples;
            let offsets = (0..s).map(|i| (i as f32 + 0.5) / s as f32).collect();
            let (strata, env_strata) = (Strata::new(s, 1), Strata::new(s, ENV_SAMPLES_SIDE));
            let mut tracer =
                Tracer { scene, accel, traced: 0, random, samplers: Vec::new(), offsets, strata, env_strata };
            let mut levels: Vec<Level> = (0..MAX_DEPTH).map(|_| Level::default()).collect();
            let mut non_finite = 0;
            // The band's rows from the image's top.
            let (top, rows) = (region.y0 + row0, pixels.len() as u32 / w);
            let mut traced = [Rgb::BLACK; (TILE * GROUP) as usize];
            for tx0 in (region.x0 / TILE * TILE..region.x1).step_by(TILE as usize) {
                let tx1 = (tx0 + TILE).min(scene.width);
                for g in top / GROUP..(top + rows).div_ceil(GROUP) {
                    let block = Block { x: tx0..tx1, rows: g * GROUP..((g + 1) * GROUP).min(scene.height) };
                    let order = block.order(scene.height);
                    let traced = &mut traced[..order.len()];
                    tracer.block(&mut levels, &order, traced);
                    // The region's pixels of the block.
                    for (&(x, y), c) in order.iter().zip(traced.iter()) {
                        let r = scene.height - 1 - y;
                        if (top..top + rows).contains(&r) && (region.x0..region.x1).contains(&x) {
                            let out = &mut pixels[((r - top) * w + x - region.x0) as usize];
                            *out = if c.is_finite() { *c } else { Rgb::BLACK };
                            non_finite += u64::from(!c.is_finite());
                        }
                    }
                }
                progress(u64::from((tx1.min(region.x1) - tx0.max(region.x0)) * rows));
            }
            RenderStats { rays: tracer.traced, non_finite }
        })
        .reduce(RenderStats::default, |a, b| RenderStats {
            rays: a.rays + b.rays,
            non_finite: a.non_finite + b.non_finite,
        });
    Ok((image, stats))
}
