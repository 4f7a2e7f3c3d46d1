//! Reference images for the demo and extension scenes in `scenes/`: each rendered at a
//! quarter of its size with 2×2 samples per pixel (the sampler is deterministic, so a
//! stochastic scene renders the same every time) and compared with `tests/refs/<scene>.png`
//! by the conformance tests' rule ([`check_against_reference`]).
//!
//! Each scene goes through every structure a user can get: each accelerator of the build
//! (Embree with the `embree` feature, the in-house BVH) with its full and its fast build,
//! all against the same reference at the same threshold.
//!
//! After an intended change to what a scene looks like, bless new references with
//! `RAY2_BLESS=1 cargo test --test integration demo_refs`, look at them, and commit them.
//! A blessing run writes the references (from the default accelerator's full build) and
//! then fails, so a leaked `RAY2_BLESS` can never pass a run. The large-mesh and HDR demos
//! need `scripts/fetch-assets`, which `scripts/test` runs.

use crate::support::{built_in, check_against_reference, render_with};
use ray2::accel::{self, AccelKind, BuildMode, BuildQuality};
use ray2::scene::Scene;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn reference(stem: &str) -> PathBuf {
    root().join("tests/refs").join(format!("{stem}.png"))
}

fn blessing() -> bool {
    std::env::var_os("RAY2_BLESS").is_some()
}

/// Renders `scenes/<stem>.xml` small and checks it through every accelerator and build
/// quality: no load warnings, every pixel finite, most of them lit, and the image as its
/// reference (or, with `RAY2_BLESS` set, written as the new reference, and a failure).
fn check_demo(stem: &str) {
    let path = root().join("scenes").join(format!("{stem}.xml"));
    let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e} (run scripts/fetch-assets?)"));
    assert!(scene.warnings.is_empty(), "{}: {:?}", path.display(), scene.warnings);
    (scene.width, scene.height, scene.samples) = (scene.width / 4, scene.height / 4, 2);
    let modes = [BuildQuality::Full, BuildQuality::Fast].map(BuildMode::from);
    let build = |kind, mode| {
        accel::build_with_mode(kind, &scene.geometry, None, mode).unwrap_or_else(|e| panic!("{e}"))
    };
    if blessing() {
        let image = render_with(&scene, &build(AccelKind::DEFAULT, modes[0]));
        image.save(&reference(stem)).unwrap_or_else(|e| panic!("{e}"));
        panic!("blessed {}; look at it, then rerun without RAY2_BLESS", reference(stem).display());
    }
    for kind in built_in() {
        for mode in modes {
            let image = render_with(&scene, &build(kind, mode));
            let lit = image.pixels.iter().filter(|p| !p.is_black()).count();
            assert!(lit > image.pixels.len() / 2, "{}: mostly black", path.display());
            check_against_reference(
                &image,
                &reference(stem),
                &format!("demo-{stem}-{kind:?}-{:?}", mode.quality),
            );
        }
    }
}

/// One test per demo scene: `test_name: "file stem"`.
macro_rules! demos {
    ($($test:ident: $stem:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                check_demo($stem);
            }
        )*
        const DEMOS: &[&str] = &[$($stem),*];
    };
}

demos! {
    bunny: "bunny",
    cornell: "cornell",
    cornell_path: "cornell-path",
    depth_of_field: "depth-of-field",
    dragon_studio: "dragon-studio",
    dragon: "dragon",
    dragon_path: "dragon-path",
    dragons: "dragons",
    glass_and_copper: "glass-and-copper",
    glossy_studio: "glossy-studio",
    metals: "metals",
    soft_shadows: "soft-shadows",
    spotlights: "spotlights",
    still_life: "still-life",
    texture_filtering: "texture-filtering",
}

/// The files in `dir` ending in `.ext`, by stem, sorted.
fn stems(dir: &Path, ext: &str) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    found.sort();
    found
}

#[test]
fn every_demo_scene_has_a_reference_test() {
    let mut listed: Vec<String> = DEMOS.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(stems(&root().join("scenes"), "xml"), listed, "scenes/ changed: update the list above");
    assert_eq!(stems(&root().join("tests/refs"), "png"), listed, "tests/refs/ holds other images");
}
