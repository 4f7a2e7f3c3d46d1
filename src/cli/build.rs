//! `ray2 build`: the in-house BVH of a scene built once and written to a file, which
//! `render --bvh` (every tile of a farm render) maps instead of building.

use super::{
    bad_input, build_words, fitted_mode, load_failure, parse_quality, parse_size, save_failure, set_memory,
    Failure,
};
use clap::Args;
use ray2::accel::{AccelKind, AnyAccel, BuildMode, BuildQuality, Bvh};
use ray2::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args)]
pub(crate) struct BuildArgs {
    /// The scene file (Ray2 XML).
    pub(crate) scene: PathBuf,
    /// The BVH file to write (any name; `.bvh` by convention).
    #[arg(short, long)]
    pub(crate) output: PathBuf,
    /// The build: fast (Morton) or full (SAH); default: as `render` would choose for the
    /// scene's whole image.
    #[arg(long, value_name = "fast|full", value_parser = parse_quality)]
    pub(crate) build_quality: Option<BuildQuality>,
    /// The most memory the whole process may take, e.g. 16G (default: what the machine has
    /// available): the leaves are compact when the full layout would not fit comfortably.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub(crate) memory: Option<u64>,
    /// No stats line.
    #[arg(short, long)]
    pub(crate) quiet: bool,
}

pub(crate) fn build(args: BuildArgs) -> Result<(), Failure> {
    set_memory(args.memory);
    ray2::input::check_file(&args.scene).map_err(|m| bad_input(format!("{}: {m}", args.scene.display())))?;
    ray2::image::check_target(&args.output).map_err(bad_input)?;
    let t0 = Instant::now();
    let scene = Scene::load(&args.scene).map_err(load_failure)?;
    let mode = fitted_mode(&scene, AccelKind::Bvh, args.build_quality)?;
    let t1 = Instant::now();
    let bvh = super::build(AccelKind::Bvh, &scene, None, mode)?;
    let AnyAccel::Bvh(bvh) = bvh else { unreachable!("an in-house BVH was asked for") };
    let t2 = Instant::now();
    let fingerprint = scene.fingerprint().map_err(load_failure)?;
    let primitives = ray2::accel::built_primitives(&scene.geometry);
    ray2::image::write_target(&args.output, |file| bvh.write_file(file, &fingerprint, primitives, mode))
        .map_err(save_failure)?;
    if !args.quiet {
        let size = std::fs::metadata(&args.output).map(|m| m.len()).unwrap_or(0);
        eprintln!(
            "{}: the BVH of {} over {primitives} primitives{}, {} | load {:.3} s, build {:.3} s, write {:.3} s",
            args.output.display(),
            args.scene.display(),
            build_words(AccelKind::Bvh, mode).iter().map(|w| format!(", {w}")).collect::<String>(),
            ray2::memory::size(size),
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            t2.elapsed().as_secs_f64(),
        );
    }
    Ok(())
}

/// The BVH of `scene` that the file at `path` holds, when it was built for this scene and
/// checks out; refused (bad input, naming the file and why) otherwise.
pub(crate) fn read_bvh(
    path: &Path,
    scene: &Scene,
    fingerprint: &str,
) -> Result<(AnyAccel, BuildMode), Failure> {
    let (bvh, mode) = Bvh::read_file(path, &scene.geometry, fingerprint)
        .map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    Ok((AnyAccel::Bvh(bvh), mode))
}
