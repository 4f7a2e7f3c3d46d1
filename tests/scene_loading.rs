//! The loader's semantics: transform order, refs, defaults, case-insensitivity.

use approx::assert_relative_eq;
use ray2::geometry::Shape;
use ray2::math::{Rgb, Vec3};
use ray2::scene::Scene;
use ray2::shader::Model;
use std::path::Path;

/// A scene with a camera and image around `body`.
pub fn scene_with(body: &str) -> String {
    format!(
        "<scene>\n<camera type=\"PerspectiveCamera\"><viewPoint>0 0 5</viewPoint></camera>\n\
         <image>4 4</image>\n{body}\n</scene>"
    )
}

fn parse(body: &str) -> Scene {
    Scene::parse(&scene_with(body), Path::new("test.xml")).unwrap_or_else(|e| panic!("{e}"))
}

fn spheres(scene: &Scene) -> &[ray2::geometry::Sphere] {
    match scene.geometry.shapes.last() {
        Some(Shape::Spheres(s)) => s,
        _ => panic!("no spheres"),
    }
}

#[test]
fn group_transforms_apply_in_document_order() {
    // M = R·T: translate first, then rotate 90° about z: (0,0,0) → (1,0,0) → (0,1,0).
    let s = parse(
        "<surface type=\"Group\"><translate>1 0 0</translate><rotate>0 0 90</rotate>\
         <surface type=\"Sphere\"/></surface>",
    );
    let c = spheres(&s)[0].transform.point(Vec3::ZERO);
    assert_relative_eq!(c.x, 0.0, epsilon = 1e-6);
    assert_relative_eq!(c.y, 1.0, epsilon = 1e-6);
    // The other order: rotate, then translate.
    let s = parse(
        "<surface type=\"Group\"><rotate>0 0 90</rotate><translate>1 0 0</translate>\
         <surface type=\"Sphere\"/></surface>",
    );
    let c = spheres(&s)[0].transform.point(Vec3::ZERO);
    assert_relative_eq!(c.x, 1.0, epsilon = 1e-6);
    assert_relative_eq!(c.y, 0.0, epsilon = 1e-6);
}

#[test]
fn rotate_is_rz_ry_rx_and_groups_nest() {
    // Rz(90)·Rx(90) maps y → z → z (x first: y→z, then z unchanged by Rz).
    // and x → x → y.
    let s = parse(
        "<surface type=\"Group\"><scale>2 2 2</scale>\
           <surface type=\"Group\"><rotate>90 0 90</rotate><surface type=\"Sphere\"/></surface>\
           <translate>0 0 10</translate>\
         </surface>",
    );
    let t = spheres(&s)[0].transform;
    // world = (T·S)·R: y → z → scaled 2 → +10.
    let p = t.point(Vec3::Y);
    assert_relative_eq!(p.z, 12.0, epsilon = 1e-5);
    let p = t.point(Vec3::X);
    assert_relative_eq!(p.y, 2.0, epsilon = 1e-5);
}

#[test]
fn names_and_refs_share_values_and_shaders() {
    let s = parse(
        "<shader name=\"red\" type=\"Lambertian\"><diffuseColor>1 0 0</diffuseColor></shader>\
         <surface type=\"Group\"><translate name=\"t\">3 0 0</translate>\
           <surface type=\"Sphere\"><shader ref=\"red\"/></surface></surface>\
         <surface type=\"Group\"><translate ref=\"t\"/><translate ref=\"t\"/>\
           <surface type=\"Sphere\"><SHADER ref=\"red\"/></surface></surface>",
    );
    let sp = spheres(&s);
    let shading = s.shading.last().unwrap();
    assert_eq!(shading, &ray2::scene::Shading::PerPrimitive(vec![ray2::shader::ShaderId(0); 2]));
    assert_relative_eq!(sp[1].transform.point(Vec3::ZERO).x, 6.0);
    assert_eq!(s.shaders.len(), 1);
}

#[test]
fn defaults_follow_the_spec() {
    let s = parse("<surface type=\"Sphere\"/><light><position>1 1 1</position></light>");
    assert_eq!(s.samples, 1);
    assert_eq!(s.exposure, 1.0);
    assert_eq!(s.background, Rgb::BLACK);
    assert_eq!(spheres(&s)[0].radius, 1.0);
    // A surface without a shader is white Lambertian.
    assert!(matches!(&s.shaders[0].model, Model::Lambertian(l) if l.diffuse == Rgb::WHITE));
    assert!(matches!(s.lights[0], ray2::light::Light::Point { .. }));
}

#[test]
fn samples_round_to_a_square_and_exposure_must_be_positive() {
    for (n, s) in [(1, 1), (2, 1), (8, 3), (16, 4), (12, 3)] {
        let scene = parse(&format!("<samples>{n}</samples><exposure>2.5</exposure>"));
        assert_eq!(scene.samples, s, "samples {n}");
        assert_eq!(scene.exposure, 2.5);
    }
    for bad in ["0", "-3"] {
        let e = Scene::parse(&scene_with(&format!("<exposure>{bad}</exposure>")), Path::new("test.xml"));
        let e = e.expect_err("refused").to_string();
        assert!(e.contains(&format!("<exposure> must be a positive number, found \"{bad}\"")), "{e}");
    }
}

/// A roughness so small that `m²` underflows renders finite pixels: a Metal's is its
/// mirror limit, a Cook–Torrance's the least roughness its lobe evaluates finitely.
#[test]
fn vanishing_roughness_renders_finite_pixels() {
    let dir = crate::support::scratch("vanishing-roughness");
    let body = "<shader name=\"m\" type=\"Metal\"><eta>0.2 0.9 1.1</eta><k>3.9 2.4 2.2</k><roughness>1e-20</roughness></shader>\
                <shader name=\"c\" type=\"CookTorrance\"><roughness>1e-20</roughness><refractiveIndex>1.5</refractiveIndex></shader>\
                <surface type=\"Sphere\"><shader ref=\"m\"/><center>-0.6 0 0</center><radius>0.5</radius></surface>\
                <surface type=\"Sphere\"><shader ref=\"c\"/><center>0.6 0 0</center><radius>0.5</radius></surface>\
                <light><position>0 0 5</position></light><light><position>0.3 0.2 5</position></light>";
    let path = dir.join("s.xml");
    std::fs::write(&path, scene_with(body).replace("<image>4 4</image>", "<image>24 24</image>")).unwrap();
    let scene = Scene::load(&path).unwrap();
    assert!(matches!(&scene.shaders[0].model, Model::Metal(m) if m.roughness == 0.0));
    assert!(
        matches!(&scene.shaders[1].model, Model::CookTorrance(c) if c.roughness == ray2::scene::MIN_ROUGHNESS)
    );
    crate::support::render_file(&path, ray2::accel::AccelKind::Naive); // asserts every pixel finite
}

#[test]
fn boxes_are_twelve_world_space_triangles() {
    let s = parse(
        "<surface type=\"Group\"><translate>10 0 0</translate>\
         <surface type=\"Box\"><minPt>-1 -1 -1</minPt><maxPt>1 1 1</maxPt></surface></surface>",
    );
    let Shape::Mesh(m) = &s.geometry.shapes[0] else { panic!("not a mesh") };
    assert_eq!(m.triangles().len(), 12);
    assert_relative_eq!(m.bounds().min.x, 9.0);
    // Corners given the other way round on some axes: the same box, as the framework has it.
    let swapped = parse("<surface type=\"Box\"><minPt>1 -1 1</minPt><maxPt>-1 1 -1</maxPt></surface>");
    let plain = parse("<surface type=\"Box\"><minPt>-1 -1 -1</minPt><maxPt>1 1 1</maxPt></surface>");
    let (Shape::Mesh(a), Shape::Mesh(b)) = (&swapped.geometry.shapes[0], &plain.geometry.shapes[0]) else {
        panic!("not meshes")
    };
    assert_eq!((a.positions(), a.triangles()), (b.positions(), b.triangles()));
}

#[test]
fn gzipped_obj_and_ply_load_like_plain_ones() {
    use std::io::Write;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gz-meshes");
    std::fs::create_dir_all(&dir).unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4 -2 -1\n";
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
               element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    for (name, text) in [("m.obj", obj), ("m.ply", ply)] {
        std::fs::write(dir.join(name), text).unwrap();
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        gz.write_all(text.as_bytes()).unwrap();
        std::fs::write(dir.join(format!("{name}.gz")), gz.finish().unwrap()).unwrap();
        let (plain, _) = ray2::scene::load_mesh(&dir.join(name)).unwrap();
        let (zipped, _) = ray2::scene::load_mesh(&dir.join(format!("{name}.gz"))).unwrap();
        assert_eq!(plain, zipped, "{name}");
    }
    // The OBJ quad is fanned into two triangles, and the negative indices resolve.
    let (m, _) = ray2::scene::load_mesh(&dir.join("m.obj")).unwrap();
    assert_eq!(m.triangles().len(), 3);
}

/// A relative path is looked up beside the scene, then against the scene set's root, the
/// scene root and the framework root (the folder above that holds `data/`), as the course's
/// framework does; a file in none is an error naming every place.
#[test]
fn files_are_found_beside_the_scene_or_from_the_framework_root() {
    let root = crate::support::scratch("framework-root");
    let scenes = root.join("data/scenes/ray2/extra");
    std::fs::create_dir_all(&scenes).unwrap();
    std::fs::create_dir_all(root.join("data/meshes")).unwrap();
    std::fs::write(root.join("data/meshes/tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(scenes.join("beside.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let mesh = |file: &str| format!("<surface type=\"Mesh\"><data>{file}</data></surface>");
    let scene = scenes.join("s.xml");
    // `../../meshes/tri.obj` from the scene set's root data/scenes/ray2/, as the course's
    // Ray 1 scenes in data/scenes/ray1/scenes_with_textures/ name `../../textures/…`.
    let files = mesh("data/meshes/tri.obj") + &mesh("beside.obj") + &mesh("../../meshes/tri.obj");
    std::fs::write(&scene, scene_with(&files)).unwrap();
    let s = Scene::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.geometry.primitive_count(), 3);
    std::fs::write(&scene, scene_with(&mesh("data/meshes/none.obj"))).unwrap();
    let e = Scene::load(&scene).expect_err("missing").to_string();
    let tried = format!(
        "data/meshes/none.obj: cannot open: no such file (tried {}, {}, {}, {})",
        scenes.join("data/meshes/none.obj").display(),
        root.join("data/scenes/ray2/data/meshes/none.obj").display(),
        root.join("data/scenes/data/meshes/none.obj").display(),
        root.join("data/meshes/none.obj").display()
    );
    assert!(e.contains(&tried), "{e}");
}

/// The fingerprint streams every file the scene read; one that cannot be read again is a
/// failure of the machine (retryable, exit 1), not bad input.
#[test]
fn a_fingerprint_that_cannot_reread_a_file_is_retryable() {
    let dir = crate::support::scratch("fingerprint-reread");
    std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(dir.join("s.xml"), scene_with("<surface type=\"Mesh\"><data>tri.obj</data></surface>"))
        .unwrap();
    let scene = Scene::load(&dir.join("s.xml")).unwrap();
    let first = scene.fingerprint().unwrap();
    assert_eq!(first, scene.fingerprint().unwrap());
    std::fs::remove_file(dir.join("tri.obj")).unwrap();
    let e = scene.fingerprint().expect_err("the mesh is gone");
    assert!(e.retryable && e.to_string().contains("tri.obj: cannot open: no such file"), "{e}");
}

/// The 2018 model: `<integrator>` and `<bsdf>`s, never mixed with `<shader>`s; a
/// MicrofacetBSDF's roughness and index count through a `<disttype>` after them, as in
/// the framework; a surface without a BSDF is a white LambertianBSDF.
#[test]
fn the_2018_model_loads_by_the_frameworks_rules() {
    use ray2::shader::{Bsdf, Distribution, Estimator, Microfacet};
    let physical = |body: &str| {
        Scene::parse(
            &scene_with(&format!("<integrator type=\"PointLightIntegrator\"/>{body}")),
            Path::new("t.xml"),
        )
    };
    let bsdf = |s: &Scene, i: usize| match &s.shaders[i].model {
        Model::Bsdf(b, _) => b.clone(),
        other => panic!("not a BSDF: {other:?}"),
    };
    let lobe = |d, alpha, eta| Microfacet { distribution: d, alpha, eta };
    let micro = |fields: &str| {
        let s = physical(&format!("<bsdf name=\"m\" type=\"MicrofacetBSDF\">{fields}</bsdf>")).unwrap();
        match bsdf(&s, 0) {
            Bsdf::Microfacet { lobe, .. } => lobe,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(
        micro("<roughness>0.2</roughness>"),
        lobe(Distribution::Beckmann, 0.5, 1.5),
        "no disttype: defaults"
    );
    let after = "<roughness>0.2</roughness><refractiveIndex>2</refractiveIndex><disttype>1</disttype>";
    assert_eq!(micro(after), lobe(Distribution::Ggx, 0.2, 2.0));
    let before = "<disttype>0</disttype><roughness>0.2</roughness>";
    assert_eq!(micro(before), lobe(Distribution::Beckmann, 0.5, 1.5), "set after disttype: no effect");
    let s = physical("<surface type=\"Sphere\"/><light><position>0 0 5</position></light>").unwrap();
    assert_eq!(bsdf(&s, 0), Bsdf::Lambertian { diffuse: ray2::math::Rgb::WHITE });
    // Glass (index 1.5 by default) and glaze; under the point-light integrator, which
    // never recurses, a glaze is its substrate and glass black.
    let s = physical(
        "<bsdf type=\"GlassBSDF\"/><bsdf type=\"GlazedBSDF\"><substrate type=\"LambertianBSDF\"/></bsdf>",
    )
    .unwrap();
    assert!(
        matches!(&s.shaders[0].model, Model::Bsdf(Bsdf::Lambertian { diffuse }, _) if *diffuse == ray2::math::Rgb::BLACK)
    );
    assert_eq!(bsdf(&s, 2), Bsdf::Lambertian { diffuse: ray2::math::Rgb::WHITE });
    let light_sampling = |body: &str| Scene::parse(&scene_with(body), Path::new("t.xml"));
    let s = light_sampling(
        "<bsdf type=\"GlassBSDF\"/><bsdf type=\"GlazedBSDF\"><substrate type=\"LambertianBSDF\"/></bsdf>",
    )
    .unwrap();
    assert!(matches!(&s.shaders[0].model, Model::Glass(g) if g.ior == 1.5));
    assert!(matches!(bsdf(&s, 2), Bsdf::Glazed { ior, .. } if ior == 1.5));
    let e = light_sampling("<bsdf type=\"GlazedBSDF\"/>").expect_err("no substrate").to_string();
    assert!(e.contains("a GlazedBSDF needs a <substrate>"), "{e}");
    // Mixing the models is refused with the reason.
    let e = physical("<shader type=\"Phong\"/>").expect_err("mixed").to_string();
    assert!(e.contains("t.xml:4:42: <shader> in a scene that uses <integrator> (line 4)"), "{e}");
    assert!(e.contains("either the 2015 model (<shader>s) or the 2018 one"), "{e}");
    let by = |integrator: &str, body: &str| {
        Scene::parse(&scene_with(&format!("<integrator type=\"{integrator}\"/>{body}")), Path::new("t.xml"))
    };
    // A glaze under MIS: its substrate's directions, balanced.
    let s =
        by("MISIntegrator", "<bsdf type=\"GlazedBSDF\"><substrate type=\"LambertianBSDF\"/></bsdf>").unwrap();
    let glaze = s.shaders.iter().find(|sh| matches!(sh.model, Model::Bsdf(Bsdf::Glazed { .. }, _)));
    assert!(matches!(glaze.expect("the glaze").model, Model::Bsdf(_, Estimator::Mis)));
    // MIS draws from each BSDF; the diagnostic integrators colour by the normal or by the
    // diffuse reflectance (glass's black) and need no lights.
    let light = "<light><position>0 0 5</position></light>";
    let two = format!("<bsdf type=\"LambertianBSDF\"><diffuseColor>0.2 0.4 0.6</diffuseColor></bsdf><bsdf type=\"GlassBSDF\"/>{light}");
    let s = by("MISIntegrator", &two).unwrap();
    assert!(matches!(&s.shaders[0].model, Model::Bsdf(Bsdf::Lambertian { .. }, Estimator::Mis)));
    assert!(s.shaders[0].balanced() && s.lights.len() == 1);
    let s = by("RGBNormals", &two).unwrap();
    assert!(s.shaders.iter().all(|sh| sh.model == Model::RgbNormals) && s.lights.is_empty());
    let s = by("ReflectanceIntegrator", &two).unwrap();
    assert_eq!(s.shaders[0].model, Model::Flat(ray2::math::Rgb::new(0.2, 0.4, 0.6)));
    assert_eq!(s.shaders[1].model, Model::Flat(ray2::math::Rgb::BLACK));
    // Without an <integrator>: light sampling, the framework's default, and a
    // RectangleLight is geometry too (two triangles emitting its intensity).
    let rect =
        "<light type=\"RectangleLight\"><position>0 2 0</position><normalDir>0 -1 0</normalDir></light>";
    let s = Scene::parse(&scene_with(&format!("<bsdf type=\"LambertianBSDF\"/>{rect}")), Path::new("t.xml"))
        .unwrap();
    assert_eq!(s.geometry.primitive_count(), 2);
    assert!(matches!(s.shaders.last().unwrap().model, Model::Emitter { .. }));
}
