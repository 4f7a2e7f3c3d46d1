//! The course's 2018 framework's scenes against its staff reference EXRs
//! (`tests/conformance2018/`, provenance in its README): linear HDR images, compared by
//! relative RMSE `√(Σ‖a − b‖²/Σ‖b‖²)` over all pixels and channels, and by the share of
//! pixels whose largest channel differs by more than 1 % of the reference's brightest.
//! The point-light scenes are deterministic (no Monte Carlo): their references are matched
//! up to f32 against f64 arithmetic.

use crate::support::{built_in, render_file};
use ray2::accel::AccelKind;
use ray2::image::{parse_exr, Image};
use std::path::{Path, PathBuf};

/// The vendored framework's root: the folder holding `data/`.
fn root() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance2018");
    assert!(dir.join("data/scenes").is_dir(), "2018 conformance data not found at {}", dir.display());
    dir
}

/// Relative RMSE of `image` against `reference`, and the share of pixels off by more
/// than 1 % of the reference's largest value.
fn difference(image: &Image, reference: &Image) -> (f64, f64) {
    assert_eq!((image.width, image.height), (reference.width, reference.height));
    let peak = reference.pixels.iter().flat_map(|p| p.to_array()).fold(0.0f32, f32::max) as f64;
    let (mut err, mut norm, mut off) = (0.0f64, 0.0f64, 0usize);
    for (a, b) in image.pixels.iter().zip(&reference.pixels) {
        let (a, b) = (a.to_array(), b.to_array());
        let worst = (0..3).map(|k| (a[k] as f64 - b[k] as f64).abs()).fold(0.0, f64::max);
        off += usize::from(worst > 0.01 * peak);
        err += (0..3).map(|k| (a[k] as f64 - b[k] as f64).powi(2)).sum::<f64>();
        norm += (0..3).map(|k| (b[k] as f64).powi(2)).sum::<f64>();
    }
    ((err / norm).sqrt(), off as f64 / image.pixels.len() as f64)
}

/// Renders `data/scenes/<scene>.xml` with `kind` and compares it with
/// `data/scenes/<folder>/reference/<name>.xml.exr` (the `slow/` scenes' references sit
/// in their parent's `reference/`).
fn check(scene: &str, kind: AccelKind, max_rmse: f64, max_off: f64) {
    let path = root().join("data/scenes").join(format!("{scene}.xml"));
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let set = Path::new(scene).iter().next().unwrap();
    let reference = root().join("data/scenes").join(set).join("reference").join(format!("{name}.exr"));
    let image = render_file(&path, kind);
    let reference = parse_exr(&std::fs::read(&reference).unwrap()).unwrap();
    let (rmse, off) = difference(&image, &reference);
    eprintln!("{scene} {kind:?}: relative RMSE {rmse:.2e}, {:.3} % of pixels off by > 1 %", off * 100.0);
    assert!(rmse <= max_rmse && off <= max_off, "{scene} {kind:?}: relative RMSE {rmse:.2e}, {off:.4} off");
}

/// The bounds: relative RMSE 0.4 % and 0.05 % of the pixels off by more than 1 % of the
/// peak. What differs is isolated pixels where f32 and the reference's f64 disagree on a
/// discrete outcome: a shadow ray grazing one of bbox-test's thin cylinders (one of its
/// four lights, a quarter of the light, 0.013 % of the pixels: relative RMSE 2.6·10⁻³) or
/// a silhouette; the bunny's RMSE is 5·10⁻⁴.
#[test]
fn point_light_scenes_match_their_references() {
    for kind in built_in() {
        check("pointLight/bunny-norms", kind, 4e-3, 5e-4);
        check("pointLight/bbox-test", kind, 4e-3, 5e-4);
    }
    check("pointLight/slow/bunny-norms-aa", AccelKind::DEFAULT, 4e-3, 5e-4);
}
