//! The `ray2` command line: parse → Scene::load → accel::build → render → Image::save,
//! and the cross-validation of accelerators.
//!
//! Exit codes, a contract for scripts and render farms: 0 success; 2 bad input or usage
//! (the same run fails the same way again: never worth retrying); 1 an internal or I/O
//! failure such as a full disk (may succeed when retried; also `crossval`'s
//! disagreements); 130 / 143 after SIGINT / SIGTERM (no temporary file is left). Every
//! error is one line on stderr, `ray2: error: …`, with control characters escaped.

mod cli;

use clap::{Parser, Subcommand};
use cli::{internal, Failure};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "ray2", version = ray2::VERSION, about = "A fast Whitted-style ray tracer for Ray2 XML scenes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png, .exr or .pfm).
    Render(cli::render::RenderArgs),
    /// Build a scene's in-house BVH once and write it to a file (for render --bvh).
    Build(cli::build::BuildArgs),
    /// Trace the same rays through every accelerator and compare the answers.
    Crossval(cli::accels::CrossvalArgs),
    /// Benchmark the accelerators side by side: build, ray throughput, render.
    Bench(cli::accels::BenchArgs),
    /// Convert an equirectangular environment map (.hdr, .exr, .pfm) to the 3×4 cubemap cross.
    Convert(cli::convert::ConvertArgs),
    /// Assemble the parts of a render (EXR files from render --tile or --crop).
    Merge(cli::merge::MergeArgs),
}

/// `message` of clap's error `e` with every value it quotes (an option's value, an unknown
/// argument) cut as the loader cuts what it echoes ([`ray2::scene::echo`]).
fn with_values_cut(message: &str, e: &clap::Error) -> String {
    use clap::error::ContextValue;
    let mut message = message.to_string();
    for (_, value) in e.context() {
        let values = match value {
            ContextValue::String(s) => vec![s.as_str()],
            ContextValue::Strings(v) => v.iter().map(String::as_str).collect(),
            _ => Vec::new(),
        };
        for v in values.into_iter().filter(|v| ray2::scene::echo(v) != *v) {
            message = message.replace(v, &ray2::scene::echo(v));
        }
    }
    message
}

/// Turns transparent huge pages off for this process (`prctl(PR_SET_THP_DISABLE)`).
///
/// Embree asks for huge pages on every block it allocates (`madvise(MADV_HUGEPAGE)`); with
/// the kernel's default `defrag=madvise` each first touch of such a block may stall in
/// direct compaction and zeroes a whole 2 MiB page. On the dragon that made Embree's builds
/// slower and their times erratic, with no measurable gain in the render (BENCHMARKS.md,
/// "End to end against Embree's viewer"). A kernel without the flag refuses it; ray2 then
/// runs as before.
fn without_transparent_huge_pages() {
    let _ = nix::sys::prctl::set_thp_disable(true);
}

/// On SIGINT or SIGTERM: remove the temporary file of an output being written, then end
/// the process at once (`_exit`) with 128 + the signal (130, 143), as a shell reports a
/// process killed by it.
fn exit_cleanly_on_signals() -> Result<(), Failure> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(internal)?;
    std::thread::Builder::new()
        .name("ray2-signals".to_string())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                ray2::image::remove_pending_outputs();
                // Not `std::process::exit`: its atexit handlers and Embree's C++ static
                // destructors would run while rayon's and Embree's threads still trace.
                #[allow(unsafe_code)]
                // SAFETY: `_exit` ends the process at once, touching no Rust state; the
                // output being written was removed just above, and nothing else is pending.
                unsafe {
                    libc::_exit(128 + signal)
                };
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
            eprintln!("ray2: error: {} (see ray2 --help)", ray2::one_line(&with_values_cut(message, &e)));
            return ExitCode::from(2);
        }
    };
    without_transparent_huge_pages();
    let result = exit_cleanly_on_signals().and_then(|()| match cli.command {
        Command::Render(args) => cli::render::render(args),
        Command::Build(args) => cli::build::build(args),
        Command::Crossval(args) => cli::accels::crossval(args),
        Command::Bench(args) => cli::accels::bench(args),
        Command::Convert(args) => cli::convert::convert(args),
        Command::Merge(args) => cli::merge::merge(args),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("ray2: error: {}", ray2::one_line(&f.message));
            ExitCode::from(f.code)
        }
    }
}
