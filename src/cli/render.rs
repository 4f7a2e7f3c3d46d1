//! `ray2 render`: a whole image, or a part of it (`--tile`, `--crop`) as an EXR part.

use super::{
    bad_input, build, build_words, fitted_mode, internal, load_failure, parse_accel, parse_quality,
    parse_size, save_failure, set_memory, Failure, MAX_THREADS,
};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use ray2::accel::{Accel, AccelKind, BuildMode, BuildQuality};
use ray2::image::{write_part, PartInfo};
use ray2::region::Region;
use ray2::scene::{Scene, MAX_SAMPLES};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

#[derive(Args)]
pub(crate) struct RenderArgs {
    /// The scene file (Ray2 XML).
    pub(crate) scene: PathBuf,
    /// Output image; default: the scene's file stem + .png in the current folder.
    #[arg(short, long)]
    pub(crate) output: Option<PathBuf>,
    /// Acceleration structure: bvh, naive or embree (overrides the scene's <accelStruct>).
    #[arg(long, value_parser = parse_accel)]
    pub(crate) accel: Option<AccelKind>,
    /// Worker threads (default: all cores), at most 1024.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=MAX_THREADS))]
    pub(crate) threads: Option<u16>,
    /// Samples per pixel, rounded to a square (overrides the scene's <samples>).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SAMPLES as i64))]
    pub(crate) samples: Option<u32>,
    /// Glossy reflections by BRDF sampling alone, without sampling the environment by its
    /// brightness (for comparisons; not with --tile or --crop).
    #[arg(long, conflicts_with_all = ["tile", "crop"])]
    pub(crate) no_env_sampling: bool,
    /// The random numbers' seed (default 0): renders with different seeds have independent
    /// noise, for measuring it (not with --tile or --crop, whose parts must share theirs).
    #[arg(long, conflicts_with_all = ["tile", "crop"])]
    pub(crate) seed: Option<u64>,
    /// Embree's build: fast (a Morton BVH per mesh) or full (SAH); default: fast when the
    /// image has fewer than 2 camera rays per primitive (not with --tile or --crop).
    #[arg(long, value_name = "fast|full", value_parser = parse_quality, conflicts_with_all = ["tile", "crop"])]
    pub(crate) build_quality: Option<BuildQuality>,
    /// The most memory the whole process may take, e.g. 16G or 800M (default: what the
    /// machine has available); acceleration structures that would not fit comfortably are
    /// built compact, and what cannot fit at all is refused before it is built.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub(crate) memory: Option<u64>,
    /// No progress bar and no stats line.
    #[arg(short, long)]
    pub(crate) quiet: bool,
    /// Check everything a render would (the output's name and folder, the scene and every
    /// file it reads, --tile or --crop, the memory) and print the image size, the region and
    /// the primitive count, without building or rendering (exit 0: a render would start).
    #[arg(long)]
    pub(crate) dry_run: bool,
    /// Render only tile I of N (0-based; bands of whole rows) into an EXR part (-o x.exr).
    #[arg(long, value_name = "I/N", value_parser = parse_tile, conflicts_with = "crop")]
    pub(crate) tile: Option<(u32, u32)>,
    /// Render only the pixels X0,X1,Y0,Y1 (half-open, y from the top) into an EXR part.
    #[arg(long, value_name = "X0,X1,Y0,Y1")]
    pub(crate) crop: Option<String>,
    /// Trace through the in-house BVH that `ray2 build` wrote for this scene to FILE,
    /// mapped instead of built (refused when it was built for another scene or version).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["accel", "build_quality"])]
    pub(crate) bvh: Option<PathBuf>,
}

/// How often a render without a terminal prints a progress line: `RAY2_PROGRESS_SECONDS`
/// (a whole number), default 5; any other value is bad input.
fn progress_every() -> Result<std::time::Duration, Failure> {
    let Ok(v) = std::env::var("RAY2_PROGRESS_SECONDS") else { return Ok(std::time::Duration::from_secs(5)) };
    match v.trim().parse::<u64>() {
        Ok(seconds) => Ok(std::time::Duration::from_secs(seconds)),
        Err(_) => Err(bad_input(format!(
            "RAY2_PROGRESS_SECONDS=\"{}\" is not a whole number of seconds",
            ray2::scene::echo(&v)
        ))),
    }
}

fn parse_tile(s: &str) -> Result<(u32, u32), String> {
    let parse = |w: &str| w.trim().parse::<u32>().ok();
    match s.split_once('/').map(|(i, n)| (parse(i), parse(n))) {
        Some((Some(i), Some(n))) if i < n => Ok((i, n)),
        _ => Err("expected I/N with 0 ≤ I < N".to_string()),
    }
}

/// What the stats line says of the structure: its build when it is not the full,
/// non-compact one (the naive scan has one), and the memory Embree took.
fn structure(kind: AccelKind, mode: BuildMode, accel: &ray2::accel::AnyAccel) -> String {
    let named = |w: &str| match (kind, w) {
        (AccelKind::Embree, "fast build") => "Embree fast build".to_string(),
        _ => w.to_string(),
    };
    let mut words: Vec<String> = build_words(kind, mode).into_iter().map(named).collect();
    if let Some(bytes) = accel.embree_memory() {
        words.push(format!("Embree {}", ray2::memory::size(bytes)));
    }
    words.iter().map(|w| format!(", {w}")).collect()
}

/// What a render of `pixels` pixels will take at its peak, with `structure` bytes for its
/// acceleration structure (its build's estimated peak, `accel::footprint`): what the
/// process holds now (the loaded scene) and the structure, plus the image twice over (its
/// floats, 12 bytes a pixel, and an encoded copy as it is written), and a quarter more of
/// it all with 64 MB for threads, buffers and the estimates' error. What `slurm-render`
/// asks Slurm for per task (`--mem`), so it errs high.
fn memory_estimate(structure: u64, pixels: u64) -> u64 {
    let peak = ray2::memory::resident() + structure + 2 * 12 * pixels;
    peak + peak / 4 + (64 << 20)
}

/// The worker threads: `--threads`, else `SLURM_CPUS_PER_TASK` when set (a task must not
/// take every core of a shared node), else all cores (`None`).
fn thread_count(arg: Option<u16>) -> Result<Option<usize>, Failure> {
    if let Some(n) = arg {
        return Ok(Some(n.into()));
    }
    let Ok(v) = std::env::var("SLURM_CPUS_PER_TASK") else { return Ok(None) };
    match v.trim().parse::<i64>() {
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(Some(n as usize)),
        _ => Err(bad_input(format!(
            "SLURM_CPUS_PER_TASK=\"{}\" is not a thread count from 1 to {MAX_THREADS}",
            ray2::scene::echo(&v)
        ))),
    }
}

pub(crate) fn render(args: RenderArgs) -> Result<(), Failure> {
    let threads = thread_count(args.threads)?;
    let every = progress_every()?;
    set_memory(args.memory);
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(internal)?;
    }
    // Before any work: a missing scene, or a wrong output extension or folder, must not
    // cost a render.
    ray2::input::check_file(&args.scene).map_err(|m| bad_input(format!("{}: {m}", args.scene.display())))?;
    let output = args.output.unwrap_or_else(|| {
        let stem = args.scene.file_stem().unwrap_or_default();
        PathBuf::from(stem).with_extension("png")
    });
    ray2::image::check_output(&output).map_err(bad_input)?;
    let part = args.tile.is_some() || args.crop.is_some();
    if part && !output.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
        let message =
            format!("{}: a part (--tile, --crop) is written as OpenEXR: name it .exr", output.display());
        return Err(bad_input(message));
    }

    let show = !args.quiet && std::io::stderr().is_terminal();
    // A spinner while loading and building (a million-triangle mesh takes a while).
    let spinner = if show { ProgressBar::new_spinner() } else { ProgressBar::hidden() };
    spinner.enable_steady_tick(std::time::Duration::from_millis(100));
    spinner.set_message(format!("loading {}", args.scene.display()));
    let t0 = Instant::now();
    let mut scene = Scene::load(&args.scene).map_err(load_failure)?;
    if let Some(n) = args.samples {
        scene.samples = Scene::samples_per_axis(n);
    }
    if args.no_env_sampling {
        scene.env_sampling = None;
    }
    if let Some(seed) = args.seed {
        scene.seed = seed;
    }
    let (w, h) = (scene.width, scene.height);
    let region = match (args.tile, &args.crop) {
        (Some((i, n)), _) => Region::tile(i, n, w, h),
        (None, Some(spec)) => Region::crop(spec, w, h),
        (None, None) => Ok(Region::full(w, h)),
    }
    .map_err(|m| bad_input(format!("{}: {m}", args.scene.display())))?;
    // (A dry run of a part checks nothing more by hashing every file the scene read
    // again; a BVH file is checked against it.) The scene's files were read once already:
    // failing to read them again is I/O.
    let fingerprint = match (part && !args.dry_run) || args.bvh.is_some() {
        true => Some(scene.fingerprint().map_err(load_failure)?),
        false => None,
    };
    let info = if part && !args.dry_run {
        Some(PartInfo {
            scene: fingerprint.clone().expect("hashed above"),
            samples: scene.samples,
            version: ray2::VERSION.into(),
            tile: args.tile,
            width: w,
            height: h,
        })
    } else {
        None
    };
    let t1 = Instant::now();
    for w in &scene.warnings {
        spinner.suspend(|| eprintln!("ray2: warning: {w}"));
    }
    spinner.set_message(format!(
        "building the acceleration structure over {} primitives",
        scene.geometry.primitive_count()
    ));
    let forced = if args.bvh.is_some() { Some(AccelKind::Bvh) } else { args.accel };
    let (kind, warning) = AccelKind::choose(forced, scene.accel, scene.geometry.primitive_count());
    let slow = (kind == AccelKind::Naive).then(|| {
        let rays = u64::from(region.width()) * u64::from(region.height()) * u64::from(scene.samples).pow(2);
        let primitives = scene.geometry.primitive_count();
        ray2::accel::slow_scan_warning(primitives, rays, rayon::current_num_threads())
    });
    for w in warning.into_iter().chain(slow.flatten()) {
        spinner.suspend(|| eprintln!("ray2: warning: {}: {w}", args.scene.display()));
    }
    let mapped = match (&args.bvh, &fingerprint) {
        (Some(file), Some(fingerprint)) => Some(super::build::read_bvh(file, &scene, fingerprint)?),
        _ => None,
    };
    let mode = match &mapped {
        Some((_, mode)) => *mode,
        None => fitted_mode(&scene, kind, args.build_quality)?,
    };
    if args.dry_run {
        spinner.finish_and_clear();
        let structure = match mapped {
            Some(_) => 0, // mapped: the page cache's, shared by every process on the machine
            None => ray2::accel::estimate(kind, mode, &scene.geometry),
        };
        let mb = |bytes: u64| bytes.div_ceil(1 << 20);
        println!(
            "{}: {w}×{h} pixels, rows {}..{} and columns {}..{}, {} primitives, {} samples per pixel, memory about {} MB ({} MB of it the acceleration structure)",
            args.scene.display(),
            region.y0,
            region.y1,
            region.x0,
            region.x1,
            scene.geometry.primitive_count(),
            scene.samples.pow(2),
            mb(memory_estimate(structure, region.area())),
            mb(structure),
        );
        return Ok(());
    }
    let from_file = mapped.is_some();
    let accel = match mapped {
        Some((bvh, _)) => bvh,
        None => build(kind, &scene, threads, mode)?,
    };
    let t2 = Instant::now();
    spinner.finish_and_clear();

    let pixels = u64::from(region.width()) * u64::from(region.height());
    let bar = if show {
        ProgressBar::new(pixels).with_style(
            ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent:>3}% eta {eta}")
                .expect("the template is valid")
                .progress_chars("=> "),
        )
    } else {
        ProgressBar::hidden()
    };
    // Without a terminal (a farm's log), a progress line at most every few seconds.
    let lines = !args.quiet && !show;
    let (done, last) = (AtomicU64::new(0), Mutex::new(Instant::now()));
    let progress = |n: u64| {
        bar.inc(n);
        let done = done.fetch_add(n, Ordering::Relaxed) + n;
        if let (true, Ok(mut last)) = (lines, last.try_lock()) {
            if last.elapsed() >= every {
                *last = Instant::now();
                eprintln!("ray2: progress {}%", done * 100 / pixels.max(1));
            }
        }
    };
    let (image, stats) = ray2::render::render_region(&scene, &accel, region, &progress).map_err(internal)?;
    bar.finish_and_clear();
    accel.health().map_err(internal)?;
    let t3 = Instant::now();
    match &info {
        Some(info) => write_part(&output, &image, region, info).map_err(save_failure)?,
        None => image.save(&output).map_err(save_failure)?,
    }
    let t4 = Instant::now();

    let rejected = accel.rejected_rays();
    if rejected > 0 {
        eprintln!(
            "ray2: warning: {rejected} rays were not finite (or beyond Embree's range) and counted as misses"
        );
    }
    if stats.non_finite > 0 {
        eprintln!(
            "ray2: warning: {} pixels were NaN or infinite and were written as black",
            stats.non_finite
        );
    }
    if !args.quiet {
        let render = (t3 - t2).as_secs_f64();
        eprintln!(
            "{}: {}×{}, {} primitives{} | load {:.3} s, build {:.3} s, render {:.3} s, write {:.3} s | {} rays, {:.2} Mrays/s",
            output.display(),
            region.width(),
            region.height(),
            scene.geometry.primitive_count(),
            structure(kind, mode, &accel) + if from_file { ", from its BVH file" } else { "" },
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            render,
            (t4 - t3).as_secs_f64(),
            stats.rays,
            stats.rays as f64 / 1e6 / render.max(1e-9),
        );
    }
    Ok(())
}
