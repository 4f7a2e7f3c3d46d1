//! What the path tracer's per-hit arithmetic alone allows of render / bare replay
//! (`ray2 bench`'s share of time spent tracing). Usage:
//! `cargo bench --bench estimator_ceiling -- SCENE.xml [ROUNDS]`.
//!
//! Every query of one render is recorded, and the closest-hit queries' hits found once.
//! Then, alternating for `ROUNDS` rounds (default 4), on all threads: the queries replayed
//! bare (time `B`), and the hits shaded with no tracing at all — each hit independent of
//! the others, so nothing waits on a ray and no bookkeeping of levels or batches is done:
//! its surface point and shader view (with the BSDF's random point), what it emits and
//! the emitter density, each light's sample (an area light's random point), the shadow
//! ray, the light's contribution and MIS weight, one environment sample when the scene
//! samples its environment, the BSDF's continuations and the roulette's number (time
//! `E`). A render of those queries needs at least `B + E`: `B/(B + E)` bounds its
//! render / bare replay from above, whatever the render's structure.

use ray2::accel::{self, Accel, AccelKind};
use ray2::math::Rgb;
use ray2::ray::{Hit, Ray};
use ray2::render::shadow_ray;
use ray2::sampler::{balance, Sampler, Strata};
use ray2::scene::Scene;
use ray2::shader::Local;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// The estimator's arithmetic at hit number `i`; a sum of what it found, so that none of
/// it is optimised away.
fn shade(scene: &Scene, strata: Strata, i: usize, (ray, hit): &(Ray, Hit)) -> f32 {
    let mut sampler = Sampler::new(scene.seed, i as u32, 0, strata);
    sampler.start(0);
    let sp = scene.surface_point(ray, hit);
    let shader = &scene.shaders[sp.shader.0 as usize];
    let sample = if shader.samples_directions() { sampler.next_2d() } else { Default::default() };
    let local = Local { n: sp.n, wo: -ray.dir.normalize(), uv: sp.uv, textures: &scene.textures, sample };
    let mut found =
        shader.emitted(&local) * shader.emission_pdf(&local, hit.t * ray.dir.length()).unwrap_or(1.0);
    for light in &scene.lights {
        let u = if light.is_area() { sampler.next_2d() } else { Default::default() };
        let s = light.sample(sp.p, u);
        let shadow = shadow_ray(&sp, s.wi, s.distance);
        found += shader.direct(&local, s.wi, s.irradiance) * shader.light_weight(&local, &s)
            + Rgb::splat(shadow.t_max);
    }
    if let (Some(sampling), Some(env)) = (&scene.env_sampling, &scene.environment) {
        if let Some(drawn) = sampling.sample(sampler.next_2d()) {
            let shadow = shadow_ray(&sp, drawn.wi, f32::INFINITY);
            if let Some((f, p)) = shader.glossy(&local, drawn.wi) {
                found += f * env.radiance(&drawn.at) * (balance(drawn.pdf, p) / drawn.pdf)
                    + Rgb::splat(shadow.origin.x);
            }
        }
    }
    let mut continuations = Vec::new();
    shader.continuations(&local, &mut continuations);
    let roulette = sampler.next_2d().x;
    continuations.iter().map(|c| c.weight.r + c.dir.x).sum::<f32>() + found.r + found.g + found.b + roulette
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: cargo bench --bench estimator_ceiling -- SCENE.xml [ROUNDS]");
        std::process::exit(2);
    };
    let rounds: usize = args.get(1).map_or(4, |r| r.parse().expect("ROUNDS: a number"));
    let scene = Scene::load(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let accel = accel::build(AccelKind::Embree, &scene.geometry, None).expect("Embree");
    let queries = ray2::bench::record(&scene, &accel).expect("the render's queries");
    let hits: Vec<(Ray, Hit)> = queries
        .iter()
        .filter(|(any, _)| !any)
        .filter_map(|(_, r)| accel.intersect(r).map(|h| (*r, h)))
        .collect();
    let strata = Strata::new(scene.samples, 1);
    let threads = rayon::current_num_threads() as f64;
    println!("{path}: {} queries, {} closest hits, {threads} threads, Embree", queries.len(), hits.len());
    println!("| round | bare replay (s) | ns per query per thread | hits shaded, no tracing (s) | ns per hit per thread | B/(B + E) |");
    println!("|---|---|---|---|---|---|");
    for round in 1..=rounds {
        let t = Instant::now();
        let found = queries
            .par_iter()
            .filter(|(any, r)| if *any { accel.occluded(r) } else { accel.intersect(r).is_some() })
            .count();
        let bare = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let sum: f32 =
            hits.par_iter().enumerate().with_min_len(256).map(|(i, h)| shade(&scene, strata, i, h)).sum();
        let shading = t.elapsed().as_secs_f64();
        std::hint::black_box((found, sum));
        println!(
            "| {round} | {bare:.3} | {:.0} | {shading:.3} | {:.0} | {:.2} |",
            bare * threads * 1e9 / queries.len() as f64,
            shading * threads * 1e9 / hits.len() as f64,
            bare / (bare + shading)
        );
    }
}
