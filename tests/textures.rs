//! Textures on meshes (OBJ `vt`) and spheres, and the cubemap seen by missing rays.

use crate::support::{render_file, scratch};
use ray2::accel::AccelKind;
use ray2::image::{write_atomically, write_pfm, write_png, Image};
use ray2::math::Rgb;
use std::path::Path;

/// 2×2 texture: red, green on top; blue, white below.
fn write_quad_png(path: &Path) {
    let rgb = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];
    write_atomically(path, |f| write_png(f, 2, 2, &rgb)).unwrap();
}

/// A parallel camera looking down −z at the unit square [0,1]², lit head-on by a
/// directional light of intensity 1: a white Lambertian shows its texture exactly.
fn flat_scene(surface: &str) -> String {
    format!(
        "<scene><camera type=\"ParallelCamera\"><viewPoint>0.5 0.5 5</viewPoint>\
         <viewWidth>1</viewWidth><viewHeight>1</viewHeight></camera><image>4 4</image>\
         <light type=\"DirectionalLight\"><direction>0 0 1</direction></light>{surface}</scene>"
    )
}

fn quadrants(img: &Image) -> [Rgb; 4] {
    let at = |x: usize, y: usize| img.pixels[y * 4 + x];
    [at(0, 0), at(3, 0), at(0, 3), at(3, 3)]
}

#[test]
fn mesh_texture_follows_vt() {
    let dir = scratch("texture-mesh");
    write_quad_png(&dir.join("quad.png"));
    std::fs::write(
        dir.join("square.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n",
    )
    .unwrap();
    let scene = flat_scene(
        "<surface type=\"Mesh\"><data>square.obj</data><shader type=\"Lambertian\">\
         <texture type=\"ClampTexture\"><image>quad.png</image></texture></shader></surface>",
    );
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let img = render_file(&dir.join("s.xml"), AccelKind::DEFAULT);
    // Pixel centres at u = ⅛ and ⅞: x = floor(2u + ½) = 0 and 2 → clamped to 1.
    let [tl, tr, bl, br] = quadrants(&img);
    assert_eq!(tl, Rgb::new(1.0, 0.0, 0.0));
    assert_eq!(tr, Rgb::new(0.0, 1.0, 0.0));
    assert_eq!(bl, Rgb::new(0.0, 0.0, 1.0));
    assert_eq!(br, Rgb::WHITE);
}

#[test]
fn sphere_texture_uses_the_object_normal() {
    let dir = scratch("texture-sphere");
    write_quad_png(&dir.join("quad.png"));
    // Two parallel rays hit the unit sphere at n = (0, ±sin 70°, cos 70°): u = ½ → x = 1;
    // v = (asin(n.y) + π/2)/π = 0.889 / 0.111 → y = floor(2(1 − v) + ½) = 0 / 2 → clamped 1.
    let scene = "<scene><camera type=\"ParallelCamera\"><viewPoint>0 0 5</viewPoint>\
        <viewWidth>0.01</viewWidth><viewHeight>3.7588</viewHeight></camera><image>1 2</image>\
        <light type=\"DirectionalLight\"><direction>0 0 1</direction></light>\
        <surface type=\"Sphere\"><shader type=\"Lambertian\"><texture type=\"ClampTexture\">\
        <image>quad.png</image></texture></shader></surface></scene>";
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let img = render_file(&dir.join("s.xml"), AccelKind::DEFAULT);
    // Lit at n·l = cos 70° = 0.342.
    let [top, bottom] = [img.pixels[0], img.pixels[1]].map(|c| c.to_array().map(|v| (v / 0.342).round()));
    assert_eq!(top, [0.0, 1.0, 0.0], "top: texel (1, 0) is green");
    assert_eq!(bottom, [1.0, 1.0, 1.0], "bottom: texel (1, 1) is white");
}

#[test]
fn missing_rays_see_the_cubemap_scaled() {
    let dir = scratch("cubemap");
    // A 3×4 cross with face size 1: pixel (col, row) holds (col, row, 1) in file order.
    let mut cross = Image::new(3, 4);
    for row in 0..4 {
        for col in 0..3 {
            cross.pixels[(3 - row) * 3 + col] = Rgb::new(col as f32, row as f32, 1.0);
        }
    }
    write_atomically(&dir.join("env.pfm"), |f| write_pfm(f, &cross)).unwrap();
    let scene = "<scene><camera type=\"PerspectiveCamera\"><viewDir>0 0 1</viewDir></camera>\
        <image>1 1</image><backColor>9 9 9</backColor>\
        <cubemap><filename>env.pfm</filename><scaleFactor>0.5</scaleFactor></cubemap></scene>";
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let img = render_file(&dir.join("s.xml"), AccelKind::DEFAULT);
    // +Z is face (1, 0), scaled by ½.
    assert_eq!(img.pixels[0], Rgb::new(0.5, 0.0, 0.5));
}

#[test]
fn convert_makes_a_cross_that_a_scene_can_use() {
    let dir = scratch("convert");
    // An equirect map: bright upper hemisphere, dark lower one.
    let mut map = Image::new(64, 32);
    for (k, p) in map.pixels.iter_mut().enumerate() {
        *p = if k / 64 < 16 { Rgb::new(4.0, 4.0, 4.0) } else { Rgb::new(0.0, 0.0, 0.25) };
    }
    write_atomically(&dir.join("sky.pfm"), |f| write_pfm(f, &map)).unwrap();
    map.save(&dir.join("sky.exr")).unwrap();
    let out = crate::support::ray2_bin()
        .args(["convert", "sky.pfm", "-o", "cross.pfm", "--face-size", "8"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cross = ray2::image::read_pfm(&dir.join("cross.pfm")).unwrap();
    assert_eq!((cross.width, cross.height), (24, 32));
    // Looking up and down through the converted cross, and through the map directly
    // (an .exr environment is equirectangular; a .pfm one is a cross).
    for file in ["cross.pfm", "sky.exr"] {
        for (dir_y, expected) in [(1.0, Rgb::new(4.0, 4.0, 4.0)), (-1.0, Rgb::new(0.0, 0.0, 0.25))] {
            let scene = format!(
                "<scene><camera type=\"PerspectiveCamera\"><viewDir>0.001 {dir_y} 0</viewDir><viewUp>1 0 0</viewUp></camera>\
                 <image>1 1</image><cubemap><filename>{file}</filename></cubemap></scene>"
            );
            std::fs::write(dir.join("s.xml"), scene).unwrap();
            let img = render_file(&dir.join("s.xml"), AccelKind::Bvh);
            assert_eq!(img.pixels[0], expected, "{file} looking {dir_y}");
        }
    }
}

#[test]
fn hdr_environment_from_the_registry_loads() {
    // The real "colorful studio" map, fetched by scripts/fetch-assets.
    let hdr = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/colorful_studio_2k.hdr");
    let image =
        ray2::image::read_float_image(&hdr).unwrap_or_else(|e| panic!("{e} (run scripts/fetch-assets)"));
    assert_eq!((image.width, image.height), (2048, 1024));
    let peak = image.pixels.iter().map(|p| p.r.max(p.g).max(p.b)).fold(0.0, f32::max);
    assert!(peak > 1000.0, "an HDR map has highlights far above 1: {peak}");
}
