//! What the subcommands share: failures and their exit codes, loading, building.

pub(crate) mod accels;
pub(crate) mod build;
pub(crate) mod convert;
pub(crate) mod merge;
pub(crate) mod render;

use ray2::accel::{self, AccelKind, AnyAccel, BuildError, BuildMode, BuildQuality};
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

pub(crate) fn parse_quality(s: &str) -> Result<BuildQuality, String> {
    match s {
        "fast" => Ok(BuildQuality::Fast),
        "full" => Ok(BuildQuality::Full),
        _ => Err("expected fast or full".to_string()),
    }
}

/// A size in bytes: a number with an optional K, M, G or T (powers of 1024), e.g. 1.5G.
pub(crate) fn parse_size(s: &str) -> Result<u64, String> {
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

/// Caps the process's memory at `--memory`, when given (before loading: the loader
/// charges the scene against the budget too).
pub(crate) fn set_memory(memory: Option<u64>) {
    if let Some(bytes) = memory {
        ray2::memory::set_limit(bytes);
    }
}

/// The build mode of `kind` for `scene` (its quality `forced`, or chosen from the whole
/// image's camera rays, so that every tile of it gets the same structure) within the
/// memory budget; refused (bad input) when even the leanest cannot fit.
pub(crate) fn fitted_mode(
    scene: &Scene,
    kind: AccelKind,
    forced: Option<BuildQuality>,
) -> Result<BuildMode, Failure> {
    let camera_rays = u64::from(scene.width) * u64::from(scene.height) * u64::from(scene.samples).pow(2);
    let quality = forced.unwrap_or_else(|| BuildQuality::for_render(camera_rays, &scene.geometry));
    accel::fit(kind, quality.into(), &scene.geometry, ray2::memory::budget())
        .map_err(|e| bad_input(format!("{}: {e}", scene.path.display())))
}

/// The words for a build that is not the full, non-compact one: "fast build", "compact"
/// (the naive scan has one build).
pub(crate) fn build_words(kind: AccelKind, mode: BuildMode) -> Vec<&'static str> {
    let mut words = Vec::new();
    if kind != AccelKind::Naive && mode.quality == BuildQuality::Fast {
        words.push("fast build");
    }
    if kind != AccelKind::Naive && mode.compact {
        words.push("compact");
    }
    words
}
