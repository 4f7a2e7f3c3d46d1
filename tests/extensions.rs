//! The extensions end to end: their XML, reproducible randomness, soft shadows that
//! converge with `<samples>`, and the thin lens's circle of confusion in a render.

use ray2::accel::{self, AccelKind};
use ray2::image::Image;
use ray2::light::Light;
use ray2::math::{Rgb, Vec3};
use ray2::scene::Scene;
use ray2::shader::Model;
use ray2::texture::Filter;
use std::path::Path;

fn parse(src: &str) -> Scene {
    Scene::parse(src, Path::new("extensions.xml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders `scene` through the BVH on a pool of `threads` threads.
fn render(scene: &Scene, threads: usize) -> Image {
    let accel = accel::build(AccelKind::Bvh, &scene.geometry, None).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| ray2::render::render(scene, &accel, &|_| {}).unwrap().0)
}

#[test]
fn the_extensions_xml_is_read() {
    let s = parse(
        r#"<scene>
  <camera type="PerspectiveCamera"><aperture>0.1</aperture><focusDistance>3</focusDistance></camera>
  <image>4 4</image>
  <light type="SpotLight"><position>0 4 0</position><direction>0 -2 0</direction>
    <beamAngle>0.09</beamAngle><falloffAngle>0.12</falloffAngle></light>
  <light type="RectangleLight"><position>0 3 0</position><normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir><width>2</width><height>0.5</height><intensity>4 4 4</intensity></light>
  <shader name="gold" type="Metal"><eta>0.18 0.42 1.37</eta><k>3.42 2.35 1.77</k></shader>
  <shader name="t" type="Lambertian">
    <texture type="RepeatTexture"><image>scenes/data/checker.png</image><filter>Bilinear</filter></texture>
  </shader>
  <cubemap><filename>scenes/data/sky.pfm</filename><filter>bilinear</filter></cubemap>
</scene>"#,
    );
    assert_eq!(s.camera.view.aperture, 0.1);
    assert_eq!(s.camera.view.focus_distance, Some(3.0));
    assert_eq!(
        s.lights[0],
        Light::Spot {
            position: Vec3::new(0.0, 4.0, 0.0),
            direction: -Vec3::Y,
            intensity: Rgb::WHITE,
            beam: 0.09,
            falloff: 0.12
        }
    );
    let Light::Rectangle { centre, half_u, half_v, normal, intensity } = s.lights[1] else { panic!() };
    assert_eq!((centre, normal, intensity), (Vec3::new(0.0, 3.0, 0.0), -Vec3::Y, Rgb::splat(4.0)));
    // u = up × w = z × (−y) = x, v = w × u = z: width along x, height along z.
    assert!((half_u - Vec3::X).length() < 1e-6 && (half_v - Vec3::Z * 0.25).length() < 1e-6);
    // Without upDir, a light facing down takes +z as up: u = z × (−y) = x.
    let t = parse(
        "<scene><camera type=\"PerspectiveCamera\"/><image>4 4</image><light type=\"RectangleLight\">\
         <normalDir>0 -1 0</normalDir></light></scene>",
    );
    let Light::Rectangle { half_u, half_v, .. } = t.lights[0] else { panic!() };
    assert!((half_u - Vec3::X * 0.5).length() < 1e-6 && (half_v - Vec3::Z * 0.5).length() < 1e-6);
    let Model::Metal(gold) = &s.shaders[0].model else { panic!() };
    assert_eq!((gold.eta, gold.roughness), (Rgb::new(0.18, 0.42, 1.37), 0.0));
    assert_eq!(s.textures[0].filter, Filter::Bilinear);
    let Some(ray2::environment::Environment::Cross(c)) = &s.environment else { panic!() };
    assert_eq!(c.filter, Filter::Bilinear);
}

/// A floor under a rectangle light with a box casting a soft shadow, `s×s` samples.
fn soft_shadow_scene(samples: u32, aperture: f32) -> Scene {
    parse(&format!(
        r#"<scene>
  <samples>{}</samples>
  <camera type="PerspectiveCamera"><viewPoint>0 4 4</viewPoint><viewDir>0 -1 -1</viewDir>
    <aperture>{aperture}</aperture><focusDistance>5.6</focusDistance></camera>
  <image>48 48</image>
  <light type="RectangleLight"><position>0 3 0</position><normalDir>0 -1 0</normalDir>
    <upDir>0 0 1</upDir><width>1.5</width><height>1.5</height><intensity>3 3 3</intensity></light>
  <surface type="Box"><minPt>-3 -1 -3</minPt><maxPt>3 0 3</maxPt></surface>
  <surface type="Box"><minPt>-0.5 0 -0.5</minPt><maxPt>0.5 1 0.5</maxPt></surface>
</scene>"#,
        samples * samples
    ))
}

#[test]
fn random_numbers_do_not_depend_on_threads_or_tiles() {
    let scene = soft_shadow_scene(2, 0.2);
    let (one, two) = (render(&scene, 1), render(&scene, 2));
    assert!(one.pixels == two.pixels, "1 and 2 threads render the same pixels");
    let again = render(&scene, 2);
    assert!(two.pixels == again.pixels, "and again");
}

#[test]
fn soft_shadows_converge_as_samples_grow() {
    let reference = render(&soft_shadow_scene(16, 0.0), 2);
    let rms = |s: u32| {
        let img = render(&soft_shadow_scene(s, 0.0), 2);
        let sum: f32 = img.pixels.iter().zip(&reference.pixels).map(|(a, b)| (a.r - b.r).powi(2)).sum();
        (sum / img.pixels.len() as f32).sqrt()
    };
    let errors: Vec<f32> = [1, 2, 4].into_iter().map(rms).collect();
    eprintln!("soft shadow RMS error at 1, 4, 16 samples: {errors:?}");
    // Independent samples would halve the error per doubling of s (N = s² quadruples);
    // the stratified light samples do better (measured: 0.35 and 0.38).
    assert!(errors[1] < 0.45 * errors[0] && errors[2] < 0.45 * errors[1], "{errors:?}");
}

/// Pixel pitch on the image plane (projDistance 1) of [`blur_of_a_point`]'s camera.
const PITCH: f32 = 0.5 / 101.0;

/// Image radius (pixels) of [`blur_of_a_point`]'s sphere seen through a pinhole.
const SPHERE_PX: f32 = 2.0;

/// A small sphere on the axis at depth `z` (its pinhole image [`SPHERE_PX`] pixels in
/// radius), seen through a lens of aperture 0.2 focused at 2: the blur's radius (pixels).
fn blur_of_a_point(z: f32) -> f32 {
    let scene = parse(&format!(
        r#"<scene>
  <samples>256</samples>
  <camera type="PerspectiveCamera"><viewWidth>0.5</viewWidth><viewHeight>0.5</viewHeight>
    <aperture>0.2</aperture><focusDistance>2</focusDistance></camera>
  <image>101 101</image>
  <shader name="n" type="RGBNormals"/>
  <surface type="Sphere"><shader ref="n"/><center>0 0 {}</center><radius>{}</radius></surface>
</scene>"#,
        -z,
        SPHERE_PX * PITCH * z
    ));
    let img = render(&scene, 2);
    // The weighted second moment of the blur about the image centre: a uniform disk of
    // radius R has mean r² = R²/2.
    let (mut w, mut w_r2) = (0.0f64, 0.0f64);
    for (k, p) in img.pixels.iter().enumerate() {
        let (x, y) = ((k % 101) as f64 - 50.0, (k / 101) as f64 - 50.0);
        let v = f64::from(p.r + p.g + p.b);
        w += v;
        w_r2 += v * (x * x + y * y);
    }
    (2.0 * w_r2 / w).sqrt() as f32
}

#[test]
fn out_of_focus_points_blur_to_the_circle_of_confusion() {
    // The thin-lens circle of confusion on the image plane has diameter
    // A·d·|1/F − 1/z| = 0.2·|1/2 − 1/z|. Second moments add under convolution, so the
    // blur of the sphere's own disk (radius r_s) over the pixel (E[x² + y²] = 1/6) by the
    // circle (radius R) measures sqrt(R² + r_s² + 1/3).
    let expected = |coc_radius: f32| (coc_radius * coc_radius + SPHERE_PX * SPHERE_PX + 1.0 / 3.0).sqrt();
    for z in [4.0f32, 8.0] {
        let coc = 0.2 * (0.5 - 1.0 / z) / 2.0 / PITCH;
        let measured = blur_of_a_point(z);
        assert!(
            (measured - expected(coc)).abs() < 0.05 * expected(coc),
            "z = {z}: radius {measured} px vs {} px",
            expected(coc)
        );
    }
    // In focus, the sphere keeps its own size.
    let sharp = blur_of_a_point(2.0);
    assert!(
        (sharp - expected(0.0)).abs() < 0.05 * expected(0.0),
        "in focus: {sharp} px vs {} px",
        expected(0.0)
    );
}
