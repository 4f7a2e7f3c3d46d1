//! Reference-image tests: each original staff scene rendered and compared with its
//! reference PNG ([`check_against_reference`]: at least 99.5 % of the pixels within one
//! level).

use crate::support::{
    built_in, check_against_reference, check_rows_against_reference, conformance_dir, render_file,
    render_region_with,
};
use ray2::accel::AccelKind;
use std::path::Path;

/// Renders `scenes/<set>/<name>.xml` with `kind` and checks it against its reference.
fn check(set: &str, name: &str, kind: AccelKind) {
    let dir = conformance_dir().join("scenes").join(set);
    let scene = dir.join(format!("{name}.xml"));
    let reference = dir.join("reference").join(format!("{name}.xml.png"));
    let image = render_file(&scene, kind);
    check_against_reference(&image, &reference, &format!("conformance-{set}-{name}-{kind:?}"));
}

/// Renders the middle quarter of the rows of `scenes/<set>/<name>.xml` with `kind` and
/// checks them against the same rows of its reference: the BVH on the supersampled
/// scenes, whose whole images Embree renders, and whose unsampled versions the BVH renders
/// whole (16 samples a pixel of a 1024² glass scene took minutes).
fn check_band(set: &str, name: &str, kind: AccelKind) {
    let dir = conformance_dir().join("scenes").join(set);
    let scene = ray2::scene::Scene::load(&dir.join(format!("{name}.xml"))).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (scene.width, scene.height);
    let band = ray2::region::Region { x0: 0, x1: w, y0: h * 3 / 8, y1: h * 5 / 8 };
    let accel = ray2::accel::build(kind, &scene.geometry, None).unwrap_or_else(|e| panic!("{e}"));
    let image = render_region_with(&scene, &accel, band);
    let reference = dir.join("reference").join(format!("{name}.xml.png"));
    check_rows_against_reference(
        &image,
        band.y0,
        &reference,
        &format!("conformance-{set}-{name}-{kind:?}-band"),
    );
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
    (BvhBand, $set:literal, $name:literal) => {
        #[test]
        #[allow(non_snake_case)]
        fn BvhBand() {
            check_band($set, $name, AccelKind::Bvh);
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

// The naive oracle runs where it finishes in seconds (it tests every primitive per ray);
// `BvhBand` is the BVH on the middle quarter of the rows (see `check_band`).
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
    ray2_glass_ball_aa: "ray2" / "glass-ball-aa" => [Embree, BvhBand],
    ray2_groups: "ray2" / "groups" => [Embree, Bvh, Naive],
    ray2_groups_aa: "ray2" / "groups-aa" => [Embree, BvhBand],
    ray2_overlap: "ray2" / "overlap" => [Embree, Bvh, Naive],
    ray2_overlap_aa: "ray2" / "overlap-aa" => [Embree, BvhBand],
}

#[test]
fn every_reference_has_a_test() {
    for (set, count) in [("ray1", 8), ("ray2", 7)] {
        let dir = conformance_dir().join("scenes").join(set).join("reference");
        let refs = std::fs::read_dir(dir).unwrap().count();
        assert_eq!(refs, count, "{set}: reference images changed: update the list above");
    }
}

/// The one course scene without a staff image, `ray1/bunny-shadow-scene.xml`, against
/// ray2's own render of it (`tests/refs/conformance/bunny-shadow-scene.png`, looked at
/// when it was made: the orange bunny on the white plane and the green box above it,
/// each casting its shadow on the plane), through every accelerator by the same rule; `RAY2_BLESS=1` rewrites it
/// from the default accelerator and then fails, as for the demo references.
#[test]
fn bunny_shadow_scene_matches_its_ray2_reference() {
    let path = conformance_dir().join("scenes/ray1/bunny-shadow-scene.xml");
    let reference =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/refs/conformance/bunny-shadow-scene.png");
    if std::env::var_os("RAY2_BLESS").is_some() {
        render_file(&path, AccelKind::DEFAULT).save(&reference).unwrap_or_else(|e| panic!("{e}"));
        panic!("blessed {}; look at it, then rerun without RAY2_BLESS", reference.display());
    }
    for kind in built_in() {
        let image = render_file(&path, kind);
        check_against_reference(&image, &reference, &format!("conformance-ray1-bunny-shadow-scene-{kind:?}"));
    }
}
