//! The `ray2` command line: parse → Scene::load → accel::build → render → Image::save,
//! and the cross-validation of accelerators.
//!
//! Exit codes, a contract for scripts and render farms: 0 success; 2 bad input or usage
//! (the same run fails the same way again: never worth retrying); 1 an internal or I/O
//! failure such as a full disk (may succeed when retried; also `crossval`'s
//! disagreements); 130 / 143 after SIGINT / SIGTERM (no temporary file is left). Every
//! error is one line on stderr, `ray2: error: …`, with control characters escaped.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use ray2::accel::{self, Accel, AccelKind, AnyAccel, BuildError};
use ray2::crossval::{self, RayKind};
use ray2::image::{read_part, write_part, ImageError, PartInfo};
use ray2::merge;
use ray2::region::Region;
use ray2::scene::{Scene, MAX_SAMPLES};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "ray2", version = ray2::VERSION, about = "A fast Whitted-style ray tracer for Ray2 XML scenes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png, .exr or .pfm).
    Render(RenderArgs),
    /// Trace the same rays through every accelerator and compare the answers.
    Crossval(CrossvalArgs),
    /// Benchmark the accelerators side by side: build, ray throughput, render.
    Bench(BenchArgs),
    /// Convert an equirectangular environment map (.hdr, .exr, .pfm) to the 3×4 cubemap cross.
    Convert(ConvertArgs),
    /// Assemble the parts of a render (EXR files from render --tile or --crop).
    Merge(MergeArgs),
}

#[derive(Args)]
struct MergeArgs {
    /// The parts.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The merged image (.png, .exr or .pfm).
    #[arg(short, long, required_unless_present = "missing")]
    output: Option<PathBuf>,
    /// Print the missing tile indices in Slurm's --array syntax (nothing when complete).
    #[arg(long, conflicts_with = "output")]
    missing: bool,
}

#[derive(Args)]
struct ConvertArgs {
    /// The equirectangular map (width = 2 × height).
    input: PathBuf,
    /// The cross to write (.pfm, or .exr).
    #[arg(short, long)]
    output: PathBuf,
    /// Pixels per cube face (default: a quarter of the map's width).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8192))]
    face_size: Option<u32>,
}

#[derive(Args)]
struct BenchArgs {
    /// The scene file (Ray2 XML).
    scene: PathBuf,
    /// Runs per measurement (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeats: u32,
}

#[derive(Args)]
struct RenderArgs {
    /// The scene file (Ray2 XML).
    scene: PathBuf,
    /// Output image; default: the scene's file stem + .png in the current folder.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Acceleration structure: bvh, naive or embree (overrides the scene's <accelStruct>).
    #[arg(long, value_parser = parse_accel)]
    accel: Option<AccelKind>,
    /// Worker threads (default: all cores), at most 1024.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=MAX_THREADS))]
    threads: Option<u16>,
    /// Samples per pixel, rounded to a square (overrides the scene's <samples>).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SAMPLES as i64))]
    samples: Option<u32>,
    /// No progress bar and no stats line.
    #[arg(short, long)]
    quiet: bool,
    /// Render only tile I of N (0-based; bands of whole rows) into an EXR part (-o x.exr).
    #[arg(long, value_name = "I/N", value_parser = parse_tile, conflicts_with = "crop")]
    tile: Option<(u32, u32)>,
    /// Render only the pixels X0,X1,Y0,Y1 (half-open, y from the top) into an EXR part.
    #[arg(long, value_name = "X0,X1,Y0,Y1")]
    crop: Option<String>,
}

#[derive(Args)]
struct CrossvalArgs {
    /// The scene file (Ray2 XML).
    scene: PathBuf,
    /// Rays of each kind (camera, random; secondary and shadow rays follow the camera
    /// rays), at most 10^8.
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u32).range(1..=100_000_000))]
    rays: u32,
    /// Seed of the ray generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// The naive oracle joins a cross-validation while rays × primitives stays below this.
const NAIVE_WORK_LIMIT: usize = 2_000_000_000;

/// The most worker threads `--threads` accepts.
const MAX_THREADS: i64 = 1024;

/// How often a render without a terminal prints a progress line: `RAY2_PROGRESS_SECONDS`
/// (a whole number), default 5.
fn progress_every() -> std::time::Duration {
    let seconds = std::env::var("RAY2_PROGRESS_SECONDS").ok().and_then(|v| v.trim().parse().ok());
    std::time::Duration::from_secs(seconds.unwrap_or(5))
}

fn parse_tile(s: &str) -> Result<(u32, u32), String> {
    let parse = |w: &str| w.trim().parse::<u32>().ok();
    match s.split_once('/').map(|(i, n)| (parse(i), parse(n))) {
        Some((Some(i), Some(n))) if i < n => Ok((i, n)),
        _ => Err(format!("expected I/N with 0 ≤ I < N, found \"{s}\"")),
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
            "SLURM_CPUS_PER_TASK=\"{v}\" is not a thread count from 1 to {MAX_THREADS}"
        ))),
    }
}

fn parse_accel(s: &str) -> Result<AccelKind, String> {
    AccelKind::from_name(s)
        .ok_or_else(|| format!("unknown accelerator \"{s}\" (expected bvh, naive or embree)"))
}

/// A failure and the exit code it maps to.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(e: impl ToString) -> Failure {
    Failure { code: 2, message: e.to_string() }
}

fn internal(e: impl ToString) -> Failure {
    Failure { code: 1, message: e.to_string() }
}

/// A failed save: a bad output path is bad input, a failed write an I/O failure.
fn save_failure(e: ImageError) -> Failure {
    match e {
        ImageError::UnknownFormat { .. } | ImageError::BadOutput { .. } => bad_input(e),
        ImageError::Io { .. } => internal(e),
    }
}

/// Loads a scene that must have surfaces (for `crossval` and `bench`).
fn load_with_surfaces(path: &Path) -> Result<Scene, Failure> {
    let scene = Scene::load(path).map_err(bad_input)?;
    if scene.geometry.primitive_count() == 0 {
        return Err(bad_input(format!("{}: the scene has no surfaces to trace", path.display())));
    }
    Ok(scene)
}

fn build(kind: AccelKind, scene: &Scene, threads: Option<usize>) -> Result<AnyAccel, Failure> {
    accel::build(kind, &scene.geometry, threads).map_err(|e| match e {
        BuildError::EmbreeNotBuilt | BuildError::TooLarge(_) => bad_input(e),
        BuildError::Embree(_) | BuildError::OutOfMemory(_) => internal(e),
    })
}

/// The fast accelerators this build has: Embree (with the feature) and the in-house BVH.
fn built_in() -> Vec<AccelKind> {
    if cfg!(feature = "embree") {
        vec![AccelKind::Embree, AccelKind::Bvh]
    } else {
        vec![AccelKind::Bvh]
    }
}

fn render(args: RenderArgs) -> Result<(), Failure> {
    let threads = thread_count(args.threads)?;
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
    let mut scene = Scene::load(&args.scene).map_err(bad_input)?;
    if let Some(n) = args.samples {
        scene.samples = Scene::samples_per_axis(n);
    }
    let (w, h) = (scene.width, scene.height);
    let region = match (args.tile, &args.crop) {
        (Some((i, n)), _) => Region::tile(i, n, w, h),
        (None, Some(spec)) => Region::crop(spec, w, h),
        (None, None) => Ok(Region::full(w, h)),
    }
    .map_err(|m| bad_input(format!("{}: {m}", args.scene.display())))?;
    let info = if part {
        let scene_hash = scene.fingerprint().map_err(bad_input)?;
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
    let accel = build(args.accel.or(scene.accel).unwrap_or(AccelKind::DEFAULT), &scene, threads)?;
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
    let (done, last, every) = (AtomicU64::new(0), Mutex::new(Instant::now()), progress_every());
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
            "{}: {}×{}, {} primitives | load {:.3} s, build {:.3} s, render {:.3} s | {} rays, {:.2} Mrays/s",
            output.display(),
            region.width(),
            region.height(),
            scene.geometry.primitive_count(),
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            render,
            stats.rays,
            stats.rays as f64 / 1e6 / render.max(1e-9),
        );
    }
    Ok(())
}

fn crossval(args: CrossvalArgs) -> Result<(), Failure> {
    let scene = load_with_surfaces(&args.scene)?;
    let rays = args.rays as usize;
    let mut kinds = built_in();
    // About 4 rays per requested ray in all (camera, random, secondary, shadow).
    let work = rays.saturating_mul(4).saturating_mul(scene.geometry.primitive_count());
    if work <= NAIVE_WORK_LIMIT {
        kinds.insert(0, AccelKind::Naive);
    }
    let accels = kinds.iter().map(|&k| build(k, &scene, None)).collect::<Result<Vec<_>, _>>()?;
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

fn bench(args: BenchArgs) -> Result<(), Failure> {
    use ray2::bench::{measure, RaySets};
    let t = Instant::now();
    let scene = load_with_surfaces(&args.scene)?;
    let load = t.elapsed();
    let kinds = built_in();
    let guide = build(kinds[0], &scene, None)?;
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
    println!("| accelerator | build (s) | primary (Mrays/s) | shadow (Mrays/s) | diffuse (Mrays/s) | random (Mrays/s) | render (s) | render / bare replay of its rays |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut all = Vec::new();
    for kind in kinds {
        let f = measure(kind, &scene, &rays, args.repeats as usize).map_err(internal)?;
        let m = f.throughput.map(|(r, _)| format!("{:.2}", r / 1e6));
        println!(
            "| {:?} | {:.3} | {} | {:.3} | {:.2} ({:.2} / {:.2} Mrays/s) |",
            f.kind,
            f.build.as_secs_f64(),
            m.join(" | "),
            f.render.as_secs_f64(),
            f.render_rate / f.replay,
            f.render_rate / 1e6,
            f.replay / 1e6,
        );
        all.push(f);
    }
    if let [e, b] = all.as_slice() {
        let ratio = |i: usize| format!("{:.2}", b.throughput[i].0 / e.throughput[i].0);
        println!(
            "| Bvh / Embree | {:.2} (time) | {} | {:.2} (time) | |",
            b.build.as_secs_f64() / e.build.as_secs_f64(),
            (0..4).map(ratio).collect::<Vec<_>>().join(" | "),
            b.render.as_secs_f64() / e.render.as_secs_f64()
        );
        let hits = |f: &ray2::bench::Figures| f.throughput.map(|(_, h)| h);
        if hits(e) != hits(b) {
            println!("\nnote: hit counts differ (Embree {:?}, Bvh {:?})", hits(e), hits(b));
        }
    }
    Ok(())
}

fn convert(args: ConvertArgs) -> Result<(), Failure> {
    let image = ray2::image::read_float_image(&args.input).map_err(bad_input)?;
    let face = args.face_size.unwrap_or((image.width / 4).max(1)) as usize;
    let cross = ray2::environment::Equirect { image, filter: ray2::texture::Filter::Bilinear }
        .to_cross(face)
        .and_then(|cross| cross.to_image())
        .map_err(bad_input)?;
    cross.save(&args.output).map_err(save_failure)
}

fn merge(args: MergeArgs) -> Result<(), Failure> {
    if let Some(out) = &args.output {
        ray2::image::check_output(out).map_err(bad_input)?;
    }
    let mut parts = Vec::new();
    for path in &args.parts {
        parts.push((path.clone(), read_part(path).map_err(bad_input)?));
    }
    if args.missing {
        let Some(count) = merge::check_same_render(&parts).map_err(bad_input)? else {
            return Err(bad_input("--missing needs tiles (parts made by render --tile)"));
        };
        let missing = merge::missing_tiles(&parts, count);
        if !missing.is_empty() {
            println!("{}", merge::array_syntax(&missing));
        }
        return Ok(());
    }
    let image = merge::merge(&parts).map_err(bad_input)?;
    image.save(args.output.as_deref().expect("clap requires -o without --missing")).map_err(save_failure)
}

/// `message` on one line: control characters (newlines, terminal escapes) escaped.
fn one_line(message: &str) -> String {
    message
        .chars()
        .map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() })
        .collect()
}

/// On SIGINT or SIGTERM: remove the temporary file of an output being written, then exit
/// with 128 + the signal (130, 143) as a shell reports a process killed by it.
fn exit_cleanly_on_signals() -> Result<(), Failure> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(internal)?;
    std::thread::Builder::new()
        .name("ray2-signals".to_string())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                ray2::image::remove_pending_outputs();
                std::process::exit(128 + signal);
            }
        })
        .map_err(internal)?;
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version, as clap prints them.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Usage errors in the one-line form: clap's first paragraph, without its prefix.
            let text = e.render().to_string();
            let words: Vec<&str> = text.lines().take_while(|l| !l.trim().is_empty()).map(str::trim).collect();
            let message = words.join(" ");
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            eprintln!("ray2: error: {} (see ray2 --help)", one_line(message));
            return ExitCode::from(2);
        }
    };
    let result = exit_cleanly_on_signals().and_then(|()| match cli.command {
        Command::Render(args) => render(args),
        Command::Crossval(args) => crossval(args),
        Command::Bench(args) => bench(args),
        Command::Convert(args) => convert(args),
        Command::Merge(args) => merge(args),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("ray2: error: {}", one_line(&f.message));
            ExitCode::from(f.code)
        }
    }
}
