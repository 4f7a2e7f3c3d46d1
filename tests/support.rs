//! Helpers shared by the integration tests.

use ray2::accel::{self, Accel, AccelKind};
use ray2::image::Image;
use ray2::scene::Scene;
use std::path::{Path, PathBuf};

/// The conformance suite: `RAY2_CONFORMANCE`, else `../shared/conformance` beside the
/// project. Missing data fails the test loudly; it is never skipped.
pub fn conformance_dir() -> PathBuf {
    let dir = std::env::var_os("RAY2_CONFORMANCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance"));
    assert!(
        dir.join("scenes").is_dir(),
        "conformance data not found at {} (set RAY2_CONFORMANCE to the folder holding scenes/ and meshes/)",
        dir.display()
    );
    dir
}

/// The fast accelerators this build has, as `ray2 crossval` and `bench` list them:
/// Embree (with the `embree` feature) and the in-house BVH.
pub fn built_in() -> Vec<AccelKind> {
    let mut kinds = vec![AccelKind::Bvh];
    if cfg!(feature = "embree") {
        kinds.insert(0, AccelKind::Embree);
    }
    kinds
}

/// What `ray2 crossval` prints after "through " when the naive oracle joins.
pub fn crossval_line() -> String {
    let names: Vec<String> = built_in().iter().map(|k| format!("{k:?}")).collect();
    format!("through Naive, {}", names.join(", "))
}

/// Loads and renders a scene file with accelerator `kind`.
pub fn render_file(path: &Path, kind: AccelKind) -> Image {
    let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let accel = accel::build(kind, &scene.geometry, None).unwrap_or_else(|e| panic!("{e}"));
    let (image, stats) = ray2::render::render(&scene, &accel, &|_| {}).unwrap();
    accel.health().unwrap();
    assert_eq!(stats.non_finite, 0, "{}: non-finite pixels", path.display());
    image
}

/// A scratch folder under target/ for files a test writes.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The built `ray2` binary.
pub fn ray2_bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_ray2"))
}

/// Runs `cmd` to the end, failing the test if it takes longer than `limit` (a hang: an
/// input that blocks, or work that should have been refused before it started).
pub fn run_within(mut cmd: std::process::Command, limit: std::time::Duration) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{cmd:?} still running after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}
