//! Side-by-side accelerator benchmarks (`ray2 bench`): build time, single-ray throughput
//! on the same ray sets, and the end-to-end render, for every accelerator in one run.
//!
//! Ray sets, built once from the scene and shared by all accelerators:
//! - primary: one camera ray through every pixel centre;
//! - shadow: from each primary hit towards the first light (any-hit queries);
//! - diffuse: from each primary hit, a cosine-distributed direction about the normal;
//! - random: origins uniform in the scene bounds, directions uniform on the sphere.
//!
//! The shading overhead: every query a render makes is recorded (through [`Recorder`]),
//! then replayed bare through the same accelerator; the render's rays per second over
//! the replay's is the share of time the renderer spends tracing rather than shading.
//!
//! The least shading: the same queries replayed once more with only what every render of
//! them must add — each closest hit's surface point rebuilt, each miss's environment
//! radiance and sampling density looked up — grouped as the renderer groups escapes
//! ([`crate::render::ESCAPES_AHEAD`] queries answered, their misses' texels asked for,
//! then shaded). Its rate over the bare replay's is a ceiling for the render's share (a
//! little low where camera rays miss: the render looks their density up only for rays a
//! BSDF drew, which the log does not tell apart).
//!
//! Each measurement is the best of `repeats` runs, traced in parallel with rayon.

use crate::accel::{self, Accel, AccelKind};
use crate::crossval::random_ray;
use crate::math::{Vec2, Vec3};
use crate::memory::try_with_capacity;
use crate::ray::Ray;
use crate::render::shadow_ray;
use crate::scene::Scene;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// An accelerator that logs every query (`true` for any-hit) before answering it.
pub struct Recorder<'a> {
    inner: &'a dyn Accel,
    log: Mutex<Vec<(bool, Ray)>>,
}

impl Accel for Recorder<'_> {
    fn intersect(&self, ray: &Ray) -> Option<crate::ray::Hit> {
        self.log.lock().expect("no panics while logging").push((false, *ray));
        self.inner.intersect(ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.log.lock().expect("no panics while logging").push((true, *ray));
        self.inner.occluded(ray)
    }
}

/// Every query of one render of `scene` through `accel`.
pub fn record(scene: &Scene, accel: &dyn Accel) -> Result<Vec<(bool, Ray)>, String> {
    let recorder = Recorder { inner: accel, log: Mutex::new(Vec::new()) };
    crate::render::render(scene, &recorder, &|_| {})?;
    Ok(recorder.log.into_inner().expect("no panics while logging"))
}

/// The four ray sets.
pub struct RaySets {
    pub primary: Vec<Ray>,
    pub shadow: Vec<Ray>,
    pub diffuse: Vec<Ray>,
    pub random: Vec<Ray>,
}

/// An orthonormal basis around `n`, and a cosine-distributed direction in it.
fn cosine_direction(n: Vec3, rng: &mut Pcg64Mcg) -> Vec3 {
    let (u1, u2): (f32, f32) = (rng.gen(), rng.gen());
    let r = u1.sqrt();
    let phi = std::f32::consts::TAU * u2;
    let (t, b) = n.any_orthonormal_pair();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize()
}

impl RaySets {
    /// Builds the sets (one primary ray per pixel); primary hits come from `guide`. Fails
    /// only when their memory cannot be had.
    pub fn new(scene: &Scene, guide: &dyn Accel, seed: u64) -> Result<RaySets, String> {
        let (w, h) = (scene.width, scene.height);
        let pixels = w as usize * h as usize;
        let mut primary = try_with_capacity(pixels, "the primary rays")?;
        primary.extend(
            (0..h)
                .flat_map(|y| (0..w).map(move |x| ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32)))
                .map(|(u, v)| scene.camera.ray(u, v)),
        );
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut shadow = try_with_capacity(pixels, "the shadow rays")?;
        let mut diffuse = try_with_capacity(pixels, "the diffuse rays")?;
        let mut random = try_with_capacity(pixels, "the random rays")?;
        for ray in &primary {
            let Some(hit) = guide.intersect(ray) else { continue };
            let sp = scene.surface_point(ray, &hit);
            if let Some(light) = scene.lights.first() {
                let s = light.sample(sp.p, Vec2::splat(0.5));
                shadow.push(shadow_ray(&sp, s.wi, s.distance));
            }
            // Bounce off the side the ray arrived on.
            let n = if sp.n.dot(ray.dir) > 0.0 { -sp.n } else { sp.n };
            let d = cosine_direction(n, &mut rng);
            diffuse.push(Ray::new(sp.spawn_origin(d), d));
        }
        let b = scene.geometry.bounds();
        random.extend((0..pixels).map(|_| random_ray(&mut rng, b.min, b.max)));
        Ok(RaySets { primary, shadow, diffuse, random })
    }
}

/// Wall time of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (Duration, T) {
    let t = Instant::now();
    let v = f();
    (t.elapsed(), v)
}

/// Best-of-`repeats` wall time of `f`.
fn best<T>(repeats: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut out = None;
    let mut best = Duration::MAX;
    for _ in 0..repeats.max(1) {
        // The last run's result goes before the next run starts: a structure built again
        // must not share the memory with the copy it replaces.
        drop(out.take());
        let (t, v) = timed(&mut f);
        best = best.min(t);
        out = Some(v);
    }
    (best, out.expect("at least one run"))
}

/// `count` queries per `time`, per second; `None` for none (an empty ray set has no rate).
pub fn rate(count: usize, time: Duration) -> Option<f64> {
    (count > 0).then(|| count as f64 / time.as_secs_f64())
}

/// `rate` in millions (two decimals), or "–" for none: how the tables print rates.
pub fn millions(rate: Option<f64>) -> String {
    rate.map_or("–".to_string(), |r| format!("{:.2}", r / 1e6))
}

/// Rays per second of closest-hit queries over `rays`; also returns the hit count so the
/// work cannot be optimised away and runs can be compared.
fn closest(accel: &dyn Accel, rays: &[Ray], repeats: usize) -> (Option<f64>, usize) {
    let (t, hits) = best(repeats, || rays.par_iter().filter(|r| accel.intersect(r).is_some()).count());
    (rate(rays.len(), t), hits)
}

/// Rays per second of any-hit queries.
fn any(accel: &dyn Accel, rays: &[Ray], repeats: usize) -> (Option<f64>, usize) {
    let (t, hits) = best(repeats, || rays.par_iter().filter(|r| accel.occluded(r)).count());
    (rate(rays.len(), t), hits)
}

/// One accelerator's figures.
#[derive(Clone, Debug)]
pub struct Figures {
    pub kind: AccelKind,
    pub build: Duration,
    /// (rays/s, hits) for primary, shadow, diffuse, random; no rate for an empty set.
    pub throughput: [(Option<f64>, usize); 4],
    pub render: Duration,
    /// The render's queries replayed bare and with the least shading (rays/s), and the
    /// render's own rays/s.
    pub replay: Option<f64>,
    pub least_shaded: Option<f64>,
    pub render_rate: Option<f64>,
}

/// Replays `queries` through `a` with the least shading (module docs); the sum of a
/// channel of what it found, so that none of it is optimised away.
fn least_shaded(scene: &Scene, a: &dyn Accel, queries: &[(bool, Ray)]) -> f32 {
    use crate::render::ESCAPES_AHEAD;
    let env = scene.environment.as_ref().zip(scene.env_sampling.as_ref());
    let shade = |group: &[(bool, Ray)]| {
        // The closest hits (`Some`; any-hit queries `None`), then where misses meet the map.
        let mut hits = [None; ESCAPES_AHEAD];
        for (hit, (any, ray)) in hits.iter_mut().zip(group) {
            if *any {
                std::hint::black_box(a.occluded(ray));
            } else {
                *hit = Some(a.intersect(ray));
            }
        }
        let mut points = [None; ESCAPES_AHEAD];
        for ((point, hit), (_, ray)) in points.iter_mut().zip(&hits).zip(group) {
            if let (Some(None), Some((env, sampling))) = (hit, env) {
                let at = env.locate(ray.dir);
                env.prefetch(&at);
                sampling.prefetch(&at);
                *point = Some(at);
            }
        }
        let shaded =
            hits.iter().zip(&points).zip(group).map(|((hit, point), (_, ray))| match (hit, point, env) {
                (Some(Some(hit)), _, _) => scene.surface_point(ray, hit).n.x,
                (_, Some(at), Some((env, sampling))) => env.radiance(at).r + sampling.pdf_at(at),
                (Some(None), _, _) => scene.miss(ray.dir).r,
                (None, _, _) => 0.0,
            });
        shaded.sum::<f32>()
    };
    queries.par_chunks(ESCAPES_AHEAD).map(shade).sum()
}

/// Measures `kind`, made by `make` (built, or read from a BVH file; timed as its build),
/// on `scene` with the shared `rays`.
pub fn measure(
    kind: AccelKind,
    make: &mut dyn FnMut() -> Result<accel::AnyAccel, String>,
    scene: &Scene,
    rays: &RaySets,
    repeats: usize,
) -> Result<Figures, String> {
    let (build, accel) = best(repeats, make);
    let accel = accel?;
    let a = &accel;
    let throughput = [
        closest(a, &rays.primary, repeats),
        any(a, &rays.shadow, repeats),
        closest(a, &rays.diffuse, repeats),
        closest(a, &rays.random, repeats),
    ];
    // Render and replay alternate, so both see the same state of the machine.
    let queries = record(scene, a)?;
    let (mut render, mut bare, mut least, mut rays) = (Duration::MAX, Duration::MAX, Duration::MAX, 0);
    for _ in 0..repeats.max(1) {
        let (t, rendered) = timed(|| crate::render::render(scene, a, &|_| {}));
        let stats = rendered?.1;
        (render, rays) = (render.min(t), stats.rays);
        let (t, _) = timed(|| {
            queries
                .par_iter()
                .filter(|(any, r)| if *any { a.occluded(r) } else { a.intersect(r).is_some() })
                .count()
        });
        bare = bare.min(t);
        let (t, found) = timed(|| least_shaded(scene, a, &queries));
        std::hint::black_box(found);
        least = least.min(t);
    }
    let (replay, least_shaded) = (rate(queries.len(), bare), rate(queries.len(), least));
    let render_rate = rate(rays as usize, render);
    Ok(Figures { kind, build, throughput, render, replay, least_shaded, render_rate })
}
