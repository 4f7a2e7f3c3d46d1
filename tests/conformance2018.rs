//! The course's 2018 framework's scenes against its staff reference EXRs
//! (`tests/conformance2018/`, provenance and the rules' reasoning in its README): linear
//! HDR images. The point-light scenes are deterministic: compared by relative RMSE
//! `√(Σ‖a − b‖²/Σ‖b‖²)` and the share of pixels off by more than 1 % of the reference's
//! brightest, they match up to f32 against f64 arithmetic. The Monte Carlo scenes are
//! compared by their noise: the mean `z²` of 16×16-block means against their standard
//! errors ([`z2`]) and the image mean.

use crate::support::{built_in, render_file, render_region_with};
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

/// The path of `data/scenes/<scene>.xml` and its reference image,
/// `data/scenes/<folder>/reference/<name>.xml.exr` (the `slow/` scenes' references sit in
/// their parent's `reference/`).
fn scene_and_reference(scene: &str) -> (PathBuf, Image) {
    let path = root().join("data/scenes").join(format!("{scene}.xml"));
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let set = Path::new(scene).iter().next().unwrap();
    let reference = root().join("data/scenes").join(set).join("reference").join(format!("{name}.exr"));
    (path, parse_exr(&std::fs::read(&reference).unwrap()).unwrap())
}

/// Renders `data/scenes/<scene>.xml` with `kind` and compares it with its reference.
fn check(scene: &str, kind: AccelKind, max_rmse: f64, max_off: f64) {
    let (path, reference) = scene_and_reference(scene);
    let image = render_file(&path, kind);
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

/// For blocks of `k`×`k` pixels: the mean over blocks and channels of
/// `z² = (ā − b̄)²/(s²ₐ/k² + s²ᵦ/k² + (10⁻³·(ā + b̄)/2)²)`, each block mean's difference
/// over its standard error (`s²` the variance of the block's pixels in each image), or
/// over 0.1 % of the block's mean where both are smooth. An unbiased render of the same
/// scene gives about 1 (less where a block's own variation inflates `s²`), whatever the
/// noise of either image; a biased one grows with the bias.
/// Also returns the images' mean difference over its standard error (the same blocks'),
/// `z` of the whole image's mean.
fn z2(a: &Image, b: &Image, k: u32) -> (f64, f64) {
    let (w, h) = (a.width / k, a.height / k);
    let (mut sum, mut count) = (0.0f64, 0usize);
    let (mut difference, mut variance) = (0.0f64, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let stats = |img: &Image| {
                    let vals: Vec<f64> = (0..k * k)
                        .map(|i| {
                            img.pixels[((y * k + i / k) * img.width + x * k + i % k) as usize].to_array()[c]
                                as f64
                        })
                        .collect();
                    let m = vals.iter().sum::<f64>() / vals.len() as f64;
                    let var = vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (vals.len() - 1) as f64;
                    (m, var / vals.len() as f64)
                };
                let ((ma, va), (mb, vb)) = (stats(a), stats(b));
                // A standard error of at least 0.1 % of the block's mean: a block that is
                // smooth in both (a constant background, a deterministic glass rim in one
                // of them) is no evidence of bias below that.
                let floor = (1e-3 * (ma + mb) / 2.0).powi(2);
                if va + vb + floor > 0.0 {
                    sum += (ma - mb).powi(2) / (va + vb + floor);
                    count += 1;
                }
                (difference, variance) = (difference + ma - mb, variance + va + vb + floor);
            }
        }
    }
    (sum / count.max(1) as f64, difference / variance.sqrt().max(f64::MIN_POSITIVE))
}

/// The mean over all pixels and channels.
fn mean(image: &Image) -> f64 {
    image.pixels.iter().map(|p| p.to_array().iter().map(|&c| c as f64).sum::<f64>()).sum::<f64>()
        / (3 * image.pixels.len()) as f64
}

/// Renders `data/scenes/<scene>.xml` with `kind` (its middle eighth of rows only, with
/// `band`: the slow scenes at their own sample counts) and checks it against its
/// reference by noise: mean `z²` over 16×16 blocks at most 1.5 and the means within 1 %
/// (or 4 standard errors of their difference).
fn check_noisy(scene: &str, kind: AccelKind, band: bool) {
    check_noisy_by(scene, None, kind, band);
}

/// [`check_noisy`], the scene rendered with its `<integrator>` of type `integrator`
/// instead of its own, when given.
fn check_noisy_by(scene: &str, integrator: Option<&str>, kind: AccelKind, band: bool) {
    let (path, reference) = scene_and_reference(scene);
    let mut source = std::fs::read_to_string(&path).unwrap();
    if let Some(integrator) = integrator {
        let own = source.find("<integrator type=\"").expect("the scene names its integrator");
        let end = own + source[own..].find("/>").unwrap();
        source.replace_range(own..end, &format!("<integrator type=\"{integrator}\" "));
    }
    let (image, rows) = render_source(&source, &path, kind, band);
    let w = reference.width;
    let mut same_rows = Image::new(w, rows.len() as u32);
    same_rows.pixels.copy_from_slice(&reference.pixels[(rows.start * w) as usize..(rows.end * w) as usize]);
    let by = integrator.map(|i| format!(" by {i}")).unwrap_or_default();
    agrees(&format!("{scene}{by} {kind:?}"), &image, &same_rows);
}

/// Renders scene text `source` (of the file `path`, which its paths resolve against) with
/// `kind`: every row, or with `band` the middle eighth (whole 16-row blocks); returns the
/// image and its rows.
fn render_source(source: &str, path: &Path, kind: AccelKind, band: bool) -> (Image, std::ops::Range<u32>) {
    let scene_data = ray2::scene::Scene::parse(source, path).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (scene_data.width, scene_data.height);
    let rows = if band { h * 7 / 16 / 16 * 16..h * 9 / 16 / 16 * 16 } else { 0..h };
    let region = ray2::region::Region { x0: 0, x1: w, y0: rows.start, y1: rows.end };
    let accel = ray2::accel::build(kind, &scene_data.geometry, None).unwrap_or_else(|e| panic!("{e}"));
    (render_region_with(&scene_data, &accel, region), rows)
}

/// Checks that `image` estimates `reference` (`what` names the pair): mean `z²` over
/// 16×16 blocks at most 1.5 and the means within 1 % (or 4 standard errors of their
/// difference).
fn agrees(what: &str, image: &Image, reference: &Image) {
    let ((z, zm), ratio) = (z2(image, reference, 16), mean(image) / mean(reference));
    let said = format!("{what}: mean z² {z:.3}, mean ratio {ratio:.5} (z {zm:+.2})");
    eprintln!("{said}");
    // The image means agree within 1 %, or within 4 standard errors where noise (a glossy
    // highlight's fireflies) makes the mean itself that uncertain.
    assert!(z <= 1.5 && ((ratio - 1.0).abs() <= 0.01 || zm.abs() <= 4.0), "{said}");
}

/// Light sampling (the 2018 default integrator) with rectangle lights: uniform area
/// sampling, one-sided emitters that are geometry too. Measured (tests/conformance2018/
/// README.md): mean z² 0.07–0.81, means within 0.6 %; the same renders scaled by 1.03
/// give 2.0–4000.
#[test]
fn light_sampling_scenes_match_their_references_within_noise() {
    for kind in built_in() {
        check_noisy("lightSampling/two-boxes-4lights", kind, false);
        check_noisy("lightSampling/two-boxes-1light", kind, false);
    }
    check_noisy("lightSampling/rect-plane-light", AccelKind::Bvh, true);
    check_noisy("lightSampling/teapot-rectlight-light", AccelKind::DEFAULT, true);
    check_noisy("lightSampling/slow/two-boxes-rect", AccelKind::DEFAULT, true);
}

/// GlassBSDF and GlazedBSDF under light sampling: mirror and refraction rays recursed to
/// depth 12. Glass draws one of its two by the Fresnel factor, weight 1, as the framework
/// does; the framework also draws a glaze's mirror with probability `R`, which ray2 traces
/// weighted `R` (the same mean, less noise).
#[test]
fn glass_under_light_sampling_matches_its_references() {
    for kind in built_in() {
        check_noisy("lightSampling/glass-ball", kind, false);
    }
    check_noisy("lightSampling/slow/glass-ball-aa", AccelKind::DEFAULT, true);
    check_noisy("lightSampling/overlap", AccelKind::DEFAULT, false);
}

/// The environment under light sampling: a constant cubemap (the framework's
/// `all_white.pfm`, absent from repository snapshots: made here, 1.0 everywhere, as the
/// staff references show it) sampled by brightness once per hit, and seen through a glass
/// sphere that, with a limited depth, shows only a darker rim.
#[test]
fn the_environment_lights_by_light_sampling() {
    for kind in built_in() {
        check_noisy("lightSampling/invisible-sphere", kind, false);
    }
    check_noisy("lightSampling/teapot-envlight-light", AccelKind::DEFAULT, true);
}

/// BSDF sampling: one direction per hit drawn from the BSDF (cosine-weighted for a
/// Lambertian, by half vectors from `D·cos θh` for a microfacet BSDF), bringing back what
/// it finds emitted (rectangle lights, the environment), plus the point lights; glass
/// recursed as under light sampling.
#[test]
fn bsdf_sampling_scenes_match_their_references_within_noise() {
    for kind in built_in() {
        check_noisy("bsdfSampling/bunny-norms", kind, false);
        check_noisy("bsdfSampling/glass-ball", kind, false);
    }
    check_noisy("bsdfSampling/rect-plane-bsdf", AccelKind::DEFAULT, true);
    check_noisy("bsdfSampling/slow/teapot-rectlight-bsdf", AccelKind::DEFAULT, true);
    check_noisy("bsdfSampling/slow/teapot-envlight-bsdf", AccelKind::DEFAULT, true);
}

/// Multiple importance sampling (the balance heuristic between each light's or the
/// environment's one sample and the BSDF's one direction) estimates the same image as
/// light sampling: the light-sampling scenes, their integrator made MISIntegrator, against
/// their references (the framework ships no MIS reference).
#[test]
fn mis_matches_the_light_sampling_references_within_noise() {
    let mis = Some("MISIntegrator");
    for kind in built_in() {
        check_noisy_by("lightSampling/two-boxes-1light", mis, kind, false);
    }
    check_noisy_by("lightSampling/rect-plane-light", mis, AccelKind::DEFAULT, true);
    check_noisy_by("lightSampling/teapot-rectlight-light", mis, AccelKind::DEFAULT, true);
    check_noisy_by("lightSampling/teapot-envlight-light", mis, AccelKind::DEFAULT, true);
}

/// A GlazedBSDF under the estimators that draw directions: they draw its substrate's, with
/// its substrate's density, and trace its mirror as light sampling does, so they render
/// the light-sampling image. No staff scene has a glaze under them: rect-plane-light's
/// ground made a glaze over its Lambertian, each estimator against ray2's light-sampling
/// render of the same.
#[test]
fn a_glaze_renders_alike_under_every_direct_light_estimator() {
    let (path, _) = scene_and_reference("lightSampling/rect-plane-light");
    let lambertian = "<bsdf name=\"ground\" type=\"LambertianBSDF\">\n    <diffuseColor>0.5 0.5 0.5</diffuseColor>\n  </bsdf>";
    let glazed = "<bsdf name=\"ground\" type=\"GlazedBSDF\"><refractiveIndex>1.5</refractiveIndex>\
        <substrate type=\"LambertianBSDF\"><diffuseColor>0.5 0.5 0.5</diffuseColor></substrate></bsdf>";
    let source = std::fs::read_to_string(&path).unwrap();
    assert!(source.contains(lambertian), "rect-plane-light's ground is a grey Lambertian");
    let source = source.replace(lambertian, glazed);
    let (light_sampling, _) = render_source(&source, &path, AccelKind::DEFAULT, true);
    for integrator in ["BSDFSamplingIntegrator", "MISIntegrator"] {
        let source = source.replace("LightSamplingIntegrator", integrator);
        let (image, _) = render_source(&source, &path, AccelKind::DEFAULT, true);
        agrees(&format!("a glazed rect-plane-light by {integrator}"), &image, &light_sampling);
    }
}

/// Renders a white furnace: white LambertianBSDF surfaces (albedo 1; a sphere of radius
/// 1 at the origin, plus `more`) in a constant environment of radiance 0.8, 64×64 at 16
/// samples, by `integrator`; returns the mean with its standard error over the sphere's
/// pixels (within 0.75 of the image's half width; its silhouette is at 0.8) and over the
/// pixels beyond 0.85 of it (the background, where nothing else is).
fn furnace(integrator: &str, more: &str) -> [(f64, f64); 2] {
    let source = format!(
        "<scene><samples>16</samples><integrator type=\"{integrator}\"/>\
         <camera type=\"PerspectiveCamera\"><viewPoint>0 0 5</viewPoint><viewDir>0 0 -1</viewDir>\
         <projDistance>5</projDistance><viewWidth>2.5</viewWidth><viewHeight>2.5</viewHeight></camera>\
         <image>64 64</image><bsdf name=\"white\" type=\"LambertianBSDF\"><diffuseColor>1 1 1</diffuseColor></bsdf>\
         <surface type=\"Sphere\"><bsdf ref=\"white\"/><radius>1</radius></surface>{more}\
         <environment type=\"Cubemap\"><filename>data/textures/cubemaps/all_white.pfm</filename>\
         <scaleFactor>0.8</scaleFactor></environment></scene>"
    );
    let path = root().join("data/scenes/furnace.xml");
    let scene = ray2::scene::Scene::parse(&source, &path).unwrap_or_else(|e| panic!("{e}"));
    let image = crate::support::render_scene(&scene, AccelKind::DEFAULT);
    let (mut sphere, mut outside) = (Vec::new(), Vec::new());
    for (i, p) in image.pixels.iter().enumerate() {
        let (x, y) = ((i % 64) as f32 - 31.5, (i / 64) as f32 - 31.5);
        let r = (x * x + y * y).sqrt() / 32.0;
        let value = p.to_array().iter().map(|&c| c as f64).sum::<f64>() / 3.0;
        if r < 0.75 {
            sphere.push(value);
        } else if r > 0.85 {
            outside.push(value);
        }
    }
    let stats = |v: &[f64]| {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        (mean, (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt())
    };
    let [(a, sa), (b, sb)] = [stats(&sphere), stats(&outside)];
    eprintln!("furnace {integrator}{more}: the sphere's mean {a:.5} ± {sa:.5}, the rest's {b:.5} ± {sb:.5}");
    [(a, sa), (b, sb)]
}

/// The white furnace: a white sphere in a constant environment reflects exactly what
/// arrives (a convex surface sees the whole environment above it), so every pixel's
/// expected value is the environment's 0.8, under each estimator: light sampling (the
/// environment by brightness: `3.2·cos θ` per sample, noisy), BSDF sampling
/// (cosine-weighted: 0.8 exactly), MIS (their balance) and path tracing. The sphere's mean
/// is within 4 standard errors (at least 10⁻⁴) of 0.8, the background 0.8 (up to
/// rounding).
#[test]
fn a_white_sphere_in_a_white_furnace_vanishes_under_every_estimator() {
    for integrator in ["LightSamplingIntegrator", "BSDFSamplingIntegrator", "MISIntegrator", "PathTracer"] {
        let [(mean, se), (outside, spread)] = furnace(integrator, "");
        assert!((mean - 0.8).abs() <= 4.0 * se.max(1e-4), "{integrator}: the sphere's mean {mean} ± {se}");
        assert!(
            (outside - 0.8).abs() <= 1e-6 && spread <= 1e-7,
            "{integrator}: background {outside} ± {spread}"
        );
    }
}

/// With a white floor under the sphere (touching it: a box from y = −3 to −1, wider than
/// the view) light bounces between them, and only the path tracer carries it: everything
/// still shows the environment's 0.8 (nothing absorbs; paths beyond depth 12 are all that
/// is lost), where light sampling leaves the sphere's underside and the floor around it
/// darker.
#[test]
fn the_path_tracer_carries_light_between_surfaces_in_the_furnace() {
    let floor = "<surface type=\"Box\"><bsdf ref=\"white\"/><minPt>-20 -3 -20</minPt><maxPt>20 -1 20</maxPt></surface>";
    let [(mean, se), (outside, spread)] = furnace("PathTracer", floor);
    assert!((mean - 0.8).abs() <= 4.0 * se + 2e-3, "path traced: the sphere's mean {mean} ± {se}");
    let rest = format!("path traced: the rest's mean {outside} ± {spread}");
    assert!((outside - 0.8).abs() <= 4.0 * spread + 2e-3, "{rest}");
    let [(direct, se), _] = furnace("LightSamplingIntegrator", floor);
    assert!(direct < 0.8 - 4.0 * se - 0.01, "light sampling: the sphere's mean {direct} ± {se}");
}

/// The path tracer against an independent renderer: `scenes/cornell-path.xml` (the Cornell
/// box, diffuse walls, one rectangle light, indirect light throughout) at 16 samples
/// against Mitsuba 3's path tracer on the same scene at 2 × 1024 samples
/// (`tests/mitsuba/`, made by `scripts/mitsuba-check`, which also compares the two at
/// equal sample counts), by the noise rule of [`check_noisy`]. A render without indirect
/// light (MISIntegrator: direct light only) scores 12,000 (mean ratio 0.64).
#[test]
fn the_path_tracer_matches_mitsuba_on_the_cornell_box() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = parse_exr(&std::fs::read(dir.join("tests/mitsuba/cornell-path.exr")).unwrap()).unwrap();
    let mut scene =
        ray2::scene::Scene::load(&dir.join("scenes/cornell-path.xml")).unwrap_or_else(|e| panic!("{e}"));
    scene.samples = 4;
    for kind in built_in() {
        let image = crate::support::render_scene(&scene, kind);
        let ((z, zm), ratio) = (z2(&image, &reference, 16), mean(&image) / mean(&reference));
        let said = format!("cornell-path {kind:?}: mean z² {z:.3}, mean ratio {ratio:.5} (z {zm:+.2})");
        eprintln!("{said}");
        assert!(z <= 1.5 && (ratio - 1.0).abs() <= 0.01, "{said}");
    }
}
