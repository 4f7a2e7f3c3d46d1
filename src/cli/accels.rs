//! `ray2 crossval` and `ray2 bench`: the built-in accelerators compared, for agreement
//! and for speed.

use super::{
    bad_input, build, build_words, built_in, internal, load_failure, load_with_surfaces, parse_size,
    set_memory, Failure,
};
use clap::Args;
use ray2::accel::{Accel, AccelKind, BuildMode, BuildQuality};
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
    /// The most memory the whole process may take, e.g. 16G (default: what the machine
    /// has available); the structures are built one after the other in the forms that fit
    /// together, and refused before building when even their leanest cannot.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub(crate) memory: Option<u64>,
    /// Take the in-house BVH from the file `ray2 build` wrote for this scene (mapped)
    /// instead of building it.
    #[arg(long, value_name = "FILE")]
    pub(crate) bvh: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// The scene file (Ray2 XML).
    pub(crate) scene: PathBuf,
    /// Runs per measurement (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(crate) repeats: u32,
    /// The most memory the whole process may take, e.g. 16G (default: what the machine
    /// has available); each structure is built in the form that fits (the table says
    /// which), and refused before building when even the leanest cannot.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub(crate) memory: Option<u64>,
    /// Measure the in-house BVH of the file `ray2 build` wrote for this scene (mapped; its
    /// "build" is the mapping and the check) instead of building it.
    #[arg(long, value_name = "FILE")]
    pub(crate) bvh: Option<PathBuf>,
}

/// The naive oracle joins a cross-validation while rays × primitives stays below this.
const NAIVE_WORK_LIMIT: usize = 2_000_000_000;

/// A structure's name with its build when it is not the full, non-compact one.
fn described(kind: AccelKind, mode: BuildMode) -> String {
    match build_words(kind, mode).as_slice() {
        [] => format!("{kind:?}"),
        words => format!("{kind:?} ({})", words.join(", ")),
    }
}

pub(crate) fn crossval(args: CrossvalArgs) -> Result<(), Failure> {
    set_memory(args.memory);
    let scene = load_with_surfaces(&args.scene)?;
    let rays = args.rays as usize;
    let mut kinds = built_in();
    // About 4 rays per requested ray in all (camera, random, secondary, shadow).
    let work = rays.saturating_mul(4).saturating_mul(scene.geometry.primitive_count());
    if work <= NAIVE_WORK_LIMIT {
        kinds.insert(0, AccelKind::Naive);
    }
    // One after the other, in the forms that fit together (the mesh is shared by all),
    // or nothing when they cannot; compared in `kinds`' order, the first the reference.
    // A BVH from its file is mapped first: it takes none of the budget the others share.
    let mapped = match &args.bvh {
        Some(file) => {
            let fingerprint = scene.fingerprint().map_err(load_failure)?;
            Some(super::build::read_bvh(file, &scene, &fingerprint)?)
        }
        None => None,
    };
    let to_build: Vec<AccelKind> =
        kinds.iter().copied().filter(|&k| k != AccelKind::Bvh || mapped.is_none()).collect();
    let full = BuildQuality::Full.into();
    let plan = ray2::accel::fit_in_turn(&to_build, full, &scene.geometry, ray2::memory::budget())
        .map_err(|e| bad_input(format!("{}: {e}", args.scene.display())))?;
    let mut built = Vec::new();
    for &(kind, mode) in &plan {
        built.push((kind, mode, build(kind, &scene, None, mode)?));
    }
    let from_file = mapped.is_some();
    built.extend(mapped.map(|(bvh, mode)| (AccelKind::Bvh, mode, bvh)));
    built.sort_by_key(|(kind, ..)| kinds.iter().position(|k| k == kind));
    let name = |kind: AccelKind, mode: BuildMode| match kind == AccelKind::Bvh && from_file {
        true => format!("{} from its BVH file", described(kind, mode)),
        false => described(kind, mode),
    };
    let names: Vec<String> = built.iter().map(|&(kind, mode, _)| name(kind, mode)).collect();
    let accels: Vec<_> = built.into_iter().map(|(.., accel)| accel).collect();
    let rays = crossval::ray_sets(&scene, &accels[0], rays, args.seed).map_err(internal)?;
    let count = |k: RayKind| rays.iter().filter(|(kind, _)| *kind == k).count();
    let order: Vec<String> = plan.iter().map(|&(kind, _)| format!("{kind:?}")).collect();
    let order = match order.as_slice() {
        [] => "none built".to_string(),
        _ => format!("built in the order {}", order.join(", ")),
    };
    println!(
        "crossval {}: {} rays ({}) through {} ({order})",
        args.scene.display(),
        rays.len(),
        RayKind::ALL.map(|k| format!("{k:?} {}", count(k))).join(", "),
        names.join(", "),
    );
    let mut failed = 0;
    for (accel, name) in accels.iter().zip(&names).skip(1) {
        let r = crossval::compare(&scene.geometry, &accels[0], accel, &rays);
        println!(
            "{name} vs {}: {} mismatches (hit/miss {}, t {}, normal {}, primitive {}, occlusion {}, batched otherwise than alone {}); {} ties; {} grazes; worst relative t difference {:.2e}",
            names[0],
            r.mismatches(),
            r.hit_miss,
            r.t,
            r.normal,
            r.primitive,
            r.occlusion,
            r.batch,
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
    set_memory(args.memory);
    let t = Instant::now();
    let scene = load_with_surfaces(&args.scene)?;
    let load = t.elapsed();
    let kinds = built_in();
    // One structure at a time, each in the form that fits at its turn; refused before any
    // is built when one cannot fit at all.
    let fitted = |kind: AccelKind, quality: BuildQuality| {
        ray2::accel::fit(kind, quality.into(), &scene.geometry, ray2::memory::budget())
            .map_err(|e| bad_input(format!("{}: {e}", args.scene.display())))
    };
    for &kind in &kinds {
        fitted(kind, BuildQuality::Fast)?;
    }
    // A BVH file, checked once before anything is measured.
    let file = match &args.bvh {
        Some(path) => {
            let fingerprint = scene.fingerprint().map_err(load_failure)?;
            let (_, mode) = super::build::read_bvh(path, &scene, &fingerprint)?;
            Some((path, fingerprint, mode))
        }
        None => None,
    };
    let guide = build(kinds[0], &scene, None, fitted(kinds[0], BuildQuality::Full)?)?;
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
    // The BVH of a file is measured once, in the full builds' pass.
    let measured = |kind: AccelKind, quality: BuildQuality| -> Result<Option<Figures>, Failure> {
        let (name, f) = match (&file, kind) {
            (Some(_), AccelKind::Bvh) if quality == BuildQuality::Fast => return Ok(None),
            (Some((path, fingerprint, mode)), AccelKind::Bvh) => {
                let mut make = || {
                    let read = ray2::accel::Bvh::read_file(path, &scene.geometry, fingerprint);
                    read.map(|(bvh, _)| ray2::accel::AnyAccel::Bvh(bvh))
                };
                let f = measure(kind, &mut make, &scene, &rays, args.repeats as usize).map_err(internal)?;
                (format!("{} from its BVH file", described(kind, *mode)), f)
            }
            _ => {
                let mode = fitted(kind, quality)?;
                let mut make = || {
                    ray2::accel::build_with_mode(kind, &scene.geometry, None, mode).map_err(|e| e.to_string())
                };
                let f = measure(kind, &mut make, &scene, &rays, args.repeats as usize).map_err(internal)?;
                (described(kind, mode), f)
            }
        };
        let m = f.throughput.map(|(r, _)| millions(r));
        let over = |a: Option<f64>, b: Option<f64>| {
            a.zip(b).map_or("–".to_string(), |(a, b)| format!("{:.2}", a / b))
        };
        let (ratio, ceiling) = (over(f.render_rate, f.replay), over(f.least_shaded, f.replay));
        println!(
            "| {name} | {:.3} | {} | {:.3} | {ratio} ({} / {} Mrays/s) | {ceiling} ({} Mrays/s) |",
            f.build.as_secs_f64(),
            m.join(" | "),
            f.render.as_secs_f64(),
            millions(f.render_rate),
            millions(f.replay),
            millions(f.least_shaded),
        );
        Ok(Some(f))
    };
    let mut all = Vec::new();
    for quality in [BuildQuality::Full, BuildQuality::Fast] {
        let these = kinds.iter().map(|&k| measured(k, quality)).collect::<Result<Vec<_>, _>>()?;
        let these: Vec<Figures> = these.into_iter().flatten().collect();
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
