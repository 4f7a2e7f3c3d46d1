//! The `ray2` command line: parse → Scene::load → accel::build → render → Image::save.
//! Exit codes: 0 success, 2 bad input or usage, 1 internal failure.

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use ray2::accel::{self, AccelKind, BuildError};
use ray2::scene::{Scene, MAX_SAMPLES};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "ray2", version = ray2::VERSION, about = "A fast Whitted-style ray tracer for Ray2 XML scenes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png).
    Render {
        /// The scene file (Ray2 XML).
        scene: PathBuf,
        /// Output image; default: the scene's file stem + .png in the current folder.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Acceleration structure: bvh, naive or embree (overrides the scene's <accelStruct>).
        #[arg(long, value_parser = parse_accel)]
        accel: Option<AccelKind>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Samples per pixel, rounded to a square (overrides the scene's <samples>).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SAMPLES as i64))]
        samples: Option<u32>,
        /// No progress bar and no stats line.
        #[arg(short, long)]
        quiet: bool,
    },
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
    Failure {
        code: 2,
        message: e.to_string(),
    }
}

fn internal(e: impl ToString) -> Failure {
    Failure {
        code: 1,
        message: e.to_string(),
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    let Command::Render {
        scene: scene_path,
        output,
        accel,
        threads,
        samples,
        quiet,
    } = cli.command;
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(internal)?;
    }
    let output = output.unwrap_or_else(|| {
        let stem = scene_path.file_stem().unwrap_or_default();
        PathBuf::from(stem).with_extension("png")
    });

    let t0 = Instant::now();
    let mut scene = Scene::load(&scene_path).map_err(bad_input)?;
    if let Some(n) = samples {
        scene.samples = Scene::samples_per_axis(n);
    }
    let t1 = Instant::now();
    let kind = accel.unwrap_or(scene.accel);
    let accel = accel::build(kind, &scene.geometry, threads).map_err(|e| match e {
        BuildError::EmbreeNotBuilt => bad_input(e),
        BuildError::Embree(_) => internal(e),
    })?;
    let t2 = Instant::now();

    let pixels = u64::from(scene.width) * u64::from(scene.height);
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(pixels).with_style(
            ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent:>3}% eta {eta}")
                .expect("the template is valid")
                .progress_chars("=> "),
        )
    };
    let (image, stats) = ray2::render::render(&scene, accel.as_ref(), &|n| bar.inc(n));
    bar.finish_and_clear();
    accel.health().map_err(internal)?;
    let t3 = Instant::now();
    image.save(&output).map_err(bad_input)?;

    if stats.non_finite > 0 {
        eprintln!(
            "ray2: warning: {} pixels were NaN or infinite and were written as black",
            stats.non_finite
        );
    }
    if !quiet {
        let render = (t3 - t2).as_secs_f64();
        eprintln!(
            "{}: {}×{}, {} primitives | load {:.3} s, build {:.3} s, render {:.3} s | {} rays, {:.2} Mrays/s",
            output.display(),
            scene.width,
            scene.height,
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

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("ray2: error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
