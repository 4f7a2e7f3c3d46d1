//! `ray2 render`: a whole image, or a part of it (`--tile`, `--crop`) as an EXR part.

use super::{bad_input, build, internal, load_failure, parse_accel, save_failure, Failure, MAX_THREADS};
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

fn parse_quality(s: &str) -> Result<BuildQuality, String> {
    match s {
        "fast" => Ok(BuildQuality::Fast),
        "full" => Ok(BuildQuality::Full),
        _ => Err("expected fast or full".to_string()),
    }
}

/// What the stats line says of the structure: its build when it is not the full,
/// non-compact one (the naive scan has one), and the memory Embree took.
fn structure(kind: AccelKind, mode: BuildMode, accel: &ray2::accel::AnyAccel) -> String {
    let mut words = Vec::new();
    if kind != AccelKind::Naive && mode.quality == BuildQuality::Fast {
        words.push(if kind == AccelKind::Embree { "Embree fast build" } else { "fast build" }.to_string());
    }
    if kind != AccelKind::Naive && mode.compact {
        words.push("compact".to_string());
    }
    if let Some(bytes) = accel.embree_memory() {
        words.push(format!("Embree {}", ray2::memory::size(bytes)));
    }
    words.iter().map(|w| format!(", {w}")).collect()
}

/// A size in bytes: a number with an optional K, M, G or T (powers of 1024), e.g. 1.5G.
fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (number, unit) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => (&t[..i], c.to_ascii_uppercase()),
        _ => (t, 'B'),
    };
    let scale = match unit {
        'B' => 1u64,
        'K' => 1 << 10,
        'M' => 1 << 20,
        'G' => 1 << 30,
        'T' => 1 << 40,
        _ => 0,
    };
    match number.parse::<f64>() {
        Ok(n) if scale > 0 && n.is_finite() && n >= 1.0 && n * (scale as f64) < 1.8e19 => {
            Ok((n * scale as f64) as u64)
        }
        _ => Err("expected a size such as 16G or 800M".to_string()),
    }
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
    if let Some(bytes) = args.memory {
        ray2::memory::set_limit(bytes);
    }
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
    // (A dry run checks nothing more by hashing every file the scene read again.)
    let info = if part && !args.dry_run {
        // The scene's files were read once already: failing to read them again is I/O.
        let scene_hash = scene.fingerprint().map_err(load_failure)?;
        Some(PartInfo {
            scene: scene_hash,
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
    // Chosen from the whole image, so that every tile of it gets the same structure.
    let camera_rays = u64::from(w) * u64::from(h) * u64::from(scene.samples).pow(2);
    let quality =
        args.build_quality.unwrap_or_else(|| BuildQuality::for_render(camera_rays, &scene.geometry));
    let (kind, warning) = AccelKind::choose(args.accel, scene.accel, scene.geometry.primitive_count());
    if let Some(w) = warning {
        spinner.suspend(|| eprintln!("ray2: warning: {}: {w}", args.scene.display()));
    }
    let mode = ray2::accel::fit(kind, quality.into(), &scene.geometry, ray2::memory::budget())
        .map_err(|e| bad_input(format!("{}: {e}", args.scene.display())))?;
    if args.dry_run {
        spinner.finish_and_clear();
        println!(
            "{}: {w}×{h} pixels, rows {}..{} and columns {}..{}, {} primitives, {} samples per pixel",
            args.scene.display(),
            region.y0,
            region.y1,
            region.x0,
            region.x1,
            scene.geometry.primitive_count(),
            scene.samples.pow(2)
        );
        return Ok(());
    }
    let accel = build(kind, &scene, threads, mode)?;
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
            structure(kind, mode, &accel),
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
