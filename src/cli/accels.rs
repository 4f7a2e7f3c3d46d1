//! `ray2 crossval` and `ray2 bench`: the built-in accelerators compared, for agreement
//! and for speed.

use super::{build, built_in, internal, load_with_surfaces, Failure};
use clap::Args;
use ray2::accel::{Accel, AccelKind, BuildQuality};
use ray2::crossval::{self, RayKind};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub(crate) struct CrossvalArgs {
    /// The scene file (Ray2 XML).
    pub(crate) scene: PathBuf,
    /// Rays of each kind (camera, random; secondary and shadow rays follow the camera
    /// rays), at most 10^8.
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u32).range(1..=100_000_000))]
    pub(crate) rays: u32,
    /// Seed of the ray generator.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
}

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// The scene file (Ray2 XML).
    pub(crate) scene: PathBuf,
    /// Runs per measurement (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(crate) repeats: u32,
}

/// The naive oracle joins a cross-validation while rays × primitives stays below this.
const NAIVE_WORK_LIMIT: usize = 2_000_000_000;

pub(crate) fn crossval(args: CrossvalArgs) -> Result<(), Failure> {
    let scene = load_with_surfaces(&args.scene)?;
    let rays = args.rays as usize;
    let mut kinds = built_in();
    // About 4 rays per requested ray in all (camera, random, secondary, shadow).
    let work = rays.saturating_mul(4).saturating_mul(scene.geometry.primitive_count());
    if work <= NAIVE_WORK_LIMIT {
        kinds.insert(0, AccelKind::Naive);
    }
    let accels = kinds
        .iter()
        .map(|&k| build(k, &scene, None, BuildQuality::Full.into()))
        .collect::<Result<Vec<_>, _>>()?;
    let rays = crossval::ray_sets(&scene, &accels[0], rays, args.seed).map_err(internal)?;
    let count = |k: RayKind| rays.iter().filter(|(kind, _)| *kind == k).count();
    let names: Vec<String> = kinds.iter().map(|k| format!("{k:?}")).collect();
    println!(
        "crossval {}: {} rays ({}) through {}",
        args.scene.display(),
        rays.len(),
        RayKind::ALL.map(|k| format!("{k:?} {}", count(k))).join(", "),
        names.join(", "),
    );
    let mut failed = 0;
    for (accel, name) in accels.iter().zip(&names).skip(1) {
        let r = crossval::compare(&scene.geometry, &accels[0], accel, &rays);
        println!(
            "{name} vs {}: {} mismatches (hit/miss {}, t {}, normal {}, primitive {}, occlusion {}); {} ties; {} grazes; worst relative t difference {:.2e}",
            names[0],
            r.mismatches(),
            r.hit_miss,
            r.t,
            r.normal,
            r.primitive,
            r.occlusion,
            r.ties,
            r.grazes,
            r.worst_t,
        );
        for (kind, ray, a, b) in &r.examples {
            println!("  {kind:?} ray {ray:?}: {} {a:?}, {name} {b:?}", names[0]);
        }
        failed += r.mismatches();
        accel.health().map_err(internal)?;
    }
    if failed > 0 {
        return Err(internal(format!("{failed} mismatches")));
    }
    Ok(())
}

pub(crate) fn bench(args: BenchArgs) -> Result<(), Failure> {
    use ray2::bench::{measure, millions, Figures, RaySets};
    let t = Instant::now();
    let scene = load_with_surfaces(&args.scene)?;
    let load = t.elapsed();
    let kinds = built_in();
    let guide = build(kinds[0], &scene, None, BuildQuality::Full.into())?;
    let rays = RaySets::new(&scene, &guide, 1).map_err(internal)?;
    drop(guide);
    println!(
        "bench {}: {} primitives, {}×{}, load {:.3} s, {} threads; rays: primary {}, shadow {}, diffuse {}, random {}; best of {}",
        args.scene.display(),
        scene.geometry.primitive_count(),
        scene.width,
        scene.height,
        load.as_secs_f64(),
        rayon::current_num_threads(),
        rays.primary.len(),
        rays.shadow.len(),
        rays.diffuse.len(),
        rays.random.len(),
        args.repeats,
    );
    println!();
    println!("| accelerator | build (s) | primary (Mrays/s) | shadow (Mrays/s) | diffuse (Mrays/s) | random (Mrays/s) | render (s) | render / bare replay of its rays | least shading / bare replay (its ceiling) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    // Each accelerator at its full build quality, their ratio, then the same for the fast
    // builds.
    let measured = |kind: AccelKind, quality: BuildQuality| -> Result<Figures, Failure> {
        let f = measure(kind, quality, &scene, &rays, args.repeats as usize).map_err(internal)?;
        let m = f.throughput.map(|(r, _)| millions(r));
        let over = |a: Option<f64>, b: Option<f64>| {
            a.zip(b).map_or("–".to_string(), |(a, b)| format!("{:.2}", a / b))
        };
        let (ratio, ceiling) = (over(f.render_rate, f.replay), over(f.least_shaded, f.replay));
        println!(
            "| {:?}{} | {:.3} | {} | {:.3} | {ratio} ({} / {} Mrays/s) | {ceiling} ({} Mrays/s) |",
            f.kind,
            if quality == BuildQuality::Fast { " (fast build)" } else { "" },
            f.build.as_secs_f64(),
            m.join(" | "),
            f.render.as_secs_f64(),
            millions(f.render_rate),
            millions(f.replay),
            millions(f.least_shaded),
        );
        Ok(f)
    };
    let mut all = Vec::new();
    for quality in [BuildQuality::Full, BuildQuality::Fast] {
        let these = kinds.iter().map(|&k| measured(k, quality)).collect::<Result<Vec<_>, _>>()?;
        if let [e, b] = these.as_slice() {
            let ratio = |i: usize| match (b.throughput[i].0, e.throughput[i].0) {
                (Some(b), Some(e)) => format!("{:.2}", b / e),
                _ => "–".to_string(),
            };
            println!(
                "| Bvh / Embree{} | {:.2} (time) | {} | {:.2} (time) | | |",
                if quality == BuildQuality::Fast { " (fast builds)" } else { "" },
                b.build.as_secs_f64() / e.build.as_secs_f64(),
                (0..4).map(ratio).collect::<Vec<_>>().join(" | "),
                b.render.as_secs_f64() / e.render.as_secs_f64()
            );
        }
        all.extend(these);
    }
    let hits = |f: &Figures| f.throughput.map(|(_, h)| h);
    if all.iter().any(|f| hits(f) != hits(&all[0])) {
        let each: Vec<String> = all.iter().map(|f| format!("{:?} {:?}", f.kind, hits(f))).collect();
        println!("\nnote: hit counts differ ({})", each.join(", "));
    }
    Ok(())
}
