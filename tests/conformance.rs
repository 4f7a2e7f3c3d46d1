//! Reference-image tests: each original staff scene rendered and compared with its
//! reference PNG. A scene passes when at least 99.5 % of the pixels have every channel
//! within one level. On failure, expected | difference | actual is written side by side
//! under target/ for inspection.

use crate::support::{conformance_dir, render_file};
use ray2::accel::AccelKind;
use ray2::image::{read_png_rgb8, write_atomically, write_png};
use std::path::{Path, PathBuf};

/// Share of pixels that must be within one level.
const MIN_MATCHING: f64 = 0.995;

/// The fraction of pixels whose channels all differ by at most 1, and the diff image
/// (expected | |difference|·8 | actual) as 8-bit RGB rows.
fn compare(expected: &[u8], actual: &[u8], w: usize, h: usize) -> (f64, Vec<u8>) {
    let mut matching = 0;
    let mut side = Vec::with_capacity(w * h * 9);
    for y in 0..h {
        let row = |img: &[u8]| img[y * w * 3..(y + 1) * w * 3].to_vec();
        let (e, a) = (row(expected), row(actual));
        let diff: Vec<u8> =
            e.iter().zip(&a).map(|(x, y)| (x.abs_diff(*y) as u32 * 8).min(255) as u8).collect();
        matching += e
            .chunks(3)
            .zip(a.chunks(3))
            .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.abs_diff(*y) <= 1))
            .count();
        side.extend(e);
        side.extend(diff);
        side.extend(a);
    }
    (matching as f64 / (w * h) as f64, side)
}

/// Renders `scenes/<set>/<name>.xml` with `kind` and checks it against its reference.
fn check(set: &str, name: &str, kind: AccelKind) {
    let dir = conformance_dir().join("scenes").join(set);
    let scene = dir.join(format!("{name}.xml"));
    let reference = dir.join("reference").join(format!("{name}.xml.png"));
    let (w, h, expected) = read_png_rgb8(&reference).unwrap_or_else(|e| panic!("{e}"));
    let image = render_file(&scene, kind);
    assert_eq!((image.width, image.height), (w, h), "{name}: size differs from the reference");
    let actual = image.to_rgb8().unwrap();
    let (share, side) = compare(&expected, &actual, w as usize, h as usize);
    if share < MIN_MATCHING {
        let out: PathBuf =
            Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("conformance-{set}-{name}-{kind:?}.png"));
        write_atomically(&out, |f| write_png(f, w * 3, h, &side)).unwrap();
        panic!(
            "{set}/{name} via {kind:?}: only {:.3} % of pixels within one level (need {:.1} %); see {}",
            share * 100.0,
            MIN_MATCHING * 100.0,
            out.display()
        );
    }
}

/// One test per scene and accelerator: `name: set / scene => [accelerators]`. The Embree
/// tests exist only in a build with the `embree` feature.
macro_rules! conformance {
    ($($test:ident: $set:literal / $name:literal => [$($accel:ident),*]),* $(,)?) => {$(
        mod $test {
            use super::*;
            $(accel_test!($accel, $set, $name);)*
        }
    )*};
}

macro_rules! accel_test {
    (Embree, $set:literal, $name:literal) => {
        #[cfg(feature = "embree")]
        #[test]
        #[allow(non_snake_case)]
        fn Embree() {
            check($set, $name, AccelKind::Embree);
        }
    };
    ($accel:ident, $set:literal, $name:literal) => {
        #[test]
        #[allow(non_snake_case)]
        fn $accel() {
            check($set, $name, AccelKind::$accel);
        }
    };
}

// The naive oracle runs where it finishes in seconds (it tests every primitive per ray).
conformance! {
    ray1_one_sphere: "ray1" / "one-sphere" => [Embree, Bvh, Naive],
    ray1_one_sphere_rgb_normals: "ray1" / "one-sphere-rgb-normals" => [Embree, Bvh, Naive],
    ray1_two_boxes: "ray1" / "two-boxes" => [Embree, Bvh, Naive],
    ray1_two_boxes_rgb_normals: "ray1" / "two-boxes-rgb-normals" => [Embree, Bvh, Naive],
    ray1_wire_box: "ray1" / "wire-box" => [Embree, Bvh, Naive],
    ray1_wire_box_orthographic: "ray1" / "wire-box-orthographic" => [Embree, Bvh, Naive],
    ray1_bunny: "ray1" / "bunny" => [Embree, Bvh],
    ray1_bunny_norms: "ray1" / "bunny-norms" => [Embree, Bvh],
    ray2_bunny_norms_aa: "ray2" / "bunny-norms-aa" => [Embree, Bvh],
    ray2_glass_ball: "ray2" / "glass-ball" => [Embree, Bvh, Naive],
    ray2_glass_ball_aa: "ray2" / "glass-ball-aa" => [Embree, Bvh],
    ray2_groups: "ray2" / "groups" => [Embree, Bvh, Naive],
    ray2_groups_aa: "ray2" / "groups-aa" => [Embree, Bvh],
    ray2_overlap: "ray2" / "overlap" => [Embree, Bvh, Naive],
    ray2_overlap_aa: "ray2" / "overlap-aa" => [Embree, Bvh],
}

#[test]
fn every_reference_has_a_test() {
    for (set, count) in [("ray1", 8), ("ray2", 7)] {
        let dir = conformance_dir().join("scenes").join(set).join("reference");
        let refs = std::fs::read_dir(dir).unwrap().count();
        assert_eq!(refs, count, "{set}: reference images changed: update the list above");
    }
}

#[test]
fn bunny_shadow_scene_renders() {
    let path = conformance_dir().join("scenes/ray1/bunny-shadow-scene.xml");
    let image = render_file(&path, AccelKind::DEFAULT);
    assert!(image.pixels.iter().any(|p| !p.is_black()), "the render is all black");
}

/// Every demo scene in `scenes/` loads and renders (at a quarter of its size and one
/// sample per pixel, to keep the suite quick). The large-mesh demos need
/// `scripts/fetch-assets`, which `scripts/test` runs first.
#[test]
fn demo_scenes_load_and_render() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "xml") {
            let mut scene =
                ray2::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e} (run scripts/fetch-assets?)"));
            assert!(scene.warnings.is_empty(), "{}: {:?}", path.display(), scene.warnings);
            (scene.width, scene.height, scene.samples) = (scene.width / 4, scene.height / 4, 1);
            let accel = ray2::accel::build(AccelKind::DEFAULT, &scene.geometry, None).unwrap();
            let (image, stats) = ray2::render::render(&scene, &accel, &|_| {}).unwrap();
            assert_eq!(stats.non_finite, 0, "{}", path.display());
            let lit = image.pixels.iter().filter(|p| !p.is_black()).count();
            assert!(lit > image.pixels.len() / 2, "{}: mostly black", path.display());
            count += 1;
        }
    }
    assert!(count >= 12, "demo scenes are missing from {} (found {count})", dir.display());
}
