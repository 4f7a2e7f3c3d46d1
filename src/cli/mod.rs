//! What the subcommands share: failures and their exit codes, loading, building.

pub(crate) mod accels;
pub(crate) mod convert;
pub(crate) mod merge;
pub(crate) mod render;

use ray2::accel::{self, AccelKind, AnyAccel, BuildError, BuildMode};
use ray2::image::ImageError;
use ray2::scene::{LoadError, Scene};
use std::path::Path;

/// The most worker threads `--threads` accepts.
pub(crate) const MAX_THREADS: i64 = 1024;

pub(crate) fn parse_accel(s: &str) -> Result<AccelKind, String> {
    AccelKind::from_name(s)
        .ok_or_else(|| format!("unknown accelerator \"{s}\" (expected bvh, naive or embree)"))
}

/// A failure and the exit code it maps to.
pub(crate) struct Failure {
    pub(crate) code: u8,
    pub(crate) message: String,
}

pub(crate) fn bad_input(e: impl ToString) -> Failure {
    Failure { code: 2, message: e.to_string() }
}

pub(crate) fn internal(e: impl ToString) -> Failure {
    Failure { code: 1, message: e.to_string() }
}

/// A failed load: bad input, unless the machine failed (then worth retrying).
pub(crate) fn load_failure(e: LoadError) -> Failure {
    if e.retryable {
        internal(e)
    } else {
        bad_input(e)
    }
}

/// A failed save: a bad output path is bad input, a failed write an I/O failure.
pub(crate) fn save_failure(e: ImageError) -> Failure {
    match e {
        ImageError::UnknownFormat { .. } | ImageError::BadOutput { .. } => bad_input(e),
        ImageError::Io { .. } => internal(e),
    }
}

/// Loads a scene that must have surfaces (for `crossval` and `bench`).
pub(crate) fn load_with_surfaces(path: &Path) -> Result<Scene, Failure> {
    let scene = Scene::load(path).map_err(load_failure)?;
    if scene.geometry.primitive_count() == 0 {
        return Err(bad_input(format!("{}: the scene has no surfaces to trace", path.display())));
    }
    Ok(scene)
}

pub(crate) fn build(
    kind: AccelKind,
    scene: &Scene,
    threads: Option<usize>,
    mode: BuildMode,
) -> Result<AnyAccel, Failure> {
    accel::build_with_mode(kind, &scene.geometry, threads, mode).map_err(|e| match e {
        BuildError::EmbreeNotBuilt => bad_input(e),
        BuildError::TooLarge(_) => bad_input(format!("{}: {e}", scene.path.display())),
        BuildError::Embree(_) | BuildError::OutOfMemory(_) => internal(e),
    })
}

/// The fast accelerators this build has: Embree (with the feature) and the in-house BVH.
pub(crate) fn built_in() -> Vec<AccelKind> {
    if cfg!(feature = "embree") {
        vec![AccelKind::Embree, AccelKind::Bvh]
    } else {
        vec![AccelKind::Bvh]
    }
}
