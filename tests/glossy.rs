//! Glossy reflections of environments: multiple importance sampling changes the noise,
//! never the answer. A rough metal in a constant environment gives the same image with
//! and without environment sampling (a furnace test), the MIS estimator agrees with BRDF
//! sampling alone at many samples in the real studio map, region by region, and 16 samples
//! per pixel of glossy metals in that map are within half the mean (relative RMSE 0.5)
//! of a reference. Every reference is rendered with another seed: it shares no random
//! numbers with the render it judges.

use crate::support::render_scene;
use ray2::accel::AccelKind;
use ray2::environment::{EnvSampling, Environment, Equirect};
use ray2::image::Image;
use ray2::math::Rgb;
use ray2::scene::Scene;
use ray2::texture::Filter;
use std::path::Path;

/// Renders `scene` with `side²` samples, environment sampling on or off, drawing random
/// numbers `seed`.
fn render(scene: &Scene, side: u32, env_sampling: bool, seed: u64) -> Image {
    let mut s = scene.clone();
    s.samples = side;
    s.seed = seed;
    if !env_sampling {
        s.env_sampling = None;
    }
    render_scene(&s, AccelKind::DEFAULT)
}

/// The mean of `a − b` over the pixels `keep` accepts, and its
/// standard error (pixels are independent estimates: each has its own random numbers).
fn mean_difference(a: &Image, b: &Image, keep: impl Fn(usize) -> bool) -> (f64, f64) {
    let d: Vec<f64> = (0..a.pixels.len())
        .filter(|&k| keep(k))
        .map(|k| {
            let (p, q) = (a.pixels[k], b.pixels[k]);
            f64::from((p.r + p.g + p.b) - (q.r + q.g + q.b)) / 3.0
        })
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// A sphere of `shader` filling most of a small image, in an environment of radiance 1.
fn furnace(shader: &str) -> Scene {
    let src = format!(
        r#"<scene>
  <camera type="PerspectiveCamera"><viewPoint>0 0 4</viewPoint><viewDir>0 0 -1</viewDir>
    <projDistance>2</projDistance><viewWidth>1.2</viewWidth><viewHeight>1.2</viewHeight></camera>
  <image>24 24</image>
  {shader}
  <surface type="Sphere"><shader ref="s"/><center>0 0 0</center><radius>1</radius></surface>
</scene>"#
    );
    let mut scene = Scene::parse(&src, Path::new("furnace.xml")).unwrap_or_else(|e| panic!("{e}"));
    let mut image = Image::new(16, 8);
    image.pixels.fill(Rgb::WHITE);
    let env = Environment::Equirect(Equirect { image, filter: Filter::Bilinear }, 1.0);
    scene.env_sampling = EnvSampling::new(&env).unwrap();
    scene.environment = Some(env);
    assert!(scene.env_sampling.is_some());
    scene
}

const ROUGH_COPPER: &str = r#"<shader name="s" type="Metal"><eta>0.27105 0.67693 1.3164</eta>
    <k>3.6092 2.6248 2.2921</k><roughness>0.3</roughness></shader>"#;

#[test]
fn furnace_rough_metal_is_the_same_with_and_without_environment_sampling() {
    let glazed = r#"<shader name="s" type="Glazed"><refractiveIndex>1.5</refractiveIndex>
        <substrate type="Metal"><eta>0.27105 0.67693 1.3164</eta><k>3.6092 2.6248 2.2921</k>
        <roughness>0.15</roughness></substrate></shader>"#;
    for shader in [ROUGH_COPPER, glazed] {
        let scene = furnace(shader);
        let (mis, brdf) = (render(&scene, 6, true, 0), render(&scene, 6, false, 1));
        // The background is the same in both (camera rays do not depend on the seed
        // without a lens) and left out.
        let (mean, se) = mean_difference(&mis, &brdf, |k| mis.pixels[k] != brdf.pixels[k]);
        assert!(mean.abs() < 4.0 * se + 1e-4, "{shader}: MIS − BRDF = {mean:.5} ± {se:.5}");
        // In a white furnace a convex metal shows its directional albedo: below 1, most
        // of the light.
        let centre = mis.pixels[12 * 24 + 12];
        assert!(centre.r < 1.0 && centre.r > 0.5 && centre.r > centre.b, "{shader}: {centre:?}");
    }
}

/// `scenes/glossy-studio.xml` at `1/shrink` of its size.
fn glossy_studio(shrink: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/glossy-studio.xml");
    let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e} (run scripts/fetch-assets?)"));
    (scene.width, scene.height) = (scene.width / shrink, scene.height / shrink);
    assert!(scene.env_sampling.is_some(), "the studio map is importance-sampled");
    scene
}

/// Which of a 4 × 4 grid of regions of `image` pixel `k` lies in.
fn region(image: &Image, k: usize) -> usize {
    let (w, h) = (image.width as usize, image.height as usize);
    (k / w * 4 / h) * 4 + k % w * 4 / w
}

#[test]
fn mis_agrees_with_brdf_sampling_alone_in_the_studio_map() {
    let scene = glossy_studio(5);
    let (mis, brdf) = (render(&scene, 8, true, 0), render(&scene, 32, false, 1));
    // Region by region: a bias of one sign in one part of the image and of the other
    // elsewhere would cancel in one global mean. (16 regions at 4.5 standard errors: a
    // fair estimator fails one with a probability of about 10⁻⁴.)
    for r in 0..16 {
        let (mean, se) = mean_difference(&mis, &brdf, |k| region(&mis, k) == r);
        assert!(mean.abs() < 4.5 * se + 1e-6, "region {r}: MIS 64 spp − BRDF 1024 spp = {mean:.4} ± {se:.4}");
    }
    let (mean, se) = mean_difference(&mis, &brdf, |_| true);
    assert!(mean.abs() < 4.0 * se, "MIS 64 spp − BRDF 1024 spp = {mean:.4} ± {se:.4}");
}

#[test]
fn sixteen_samples_of_glossy_metals_are_within_half_the_mean() {
    let scene = glossy_studio(4);
    let reference = render(&scene, 32, true, 1);
    let mis = render(&scene, 4, true, 0).relative_rmse(&reference);
    let brdf = render(&scene, 4, false, 0).relative_rmse(&reference);
    assert!(mis < 0.5, "16 spp with MIS: relative RMSE {mis:.3} against 1024 spp");
    assert!(brdf > 4.0 * mis, "BRDF sampling alone should be far noisier: {brdf:.3} vs {mis:.3}");
}
