//! Cross-validation: Embree, the BVH and the naive oracle agree on conformance scenes, a
//! real mesh and adversarial rays.

use crate::support::{built_in, conformance_dir, crossval_line, ray2_bin};
use ray2::accel::{self, Accel, AccelKind};
use ray2::crossval::{compare, RayKind};
use ray2::geometry::{cuboid_mesh, Geometry, Mesh, MeshArrays, Shape, Sphere, Transform};
use ray2::math::Vec3;
use ray2::ray::Ray;

fn crossval_cli(scene: &std::path::Path, rays: &str) -> String {
    let out = ray2_bin().args(["crossval", &scene.display().to_string(), "--rays", rays]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    stdout
}

#[test]
fn conformance_scenes_agree_through_every_accelerator() {
    for scene in ["ray1/wire-box", "ray1/bunny-norms", "ray2/groups", "ray2/glass-ball", "ray2/overlap"] {
        let path = conformance_dir().join(format!("scenes/{scene}.xml"));
        let out = crossval_cli(&path, "20000");
        assert!(out.contains(&crossval_line()), "{out}");
        assert_eq!(out.matches(": 0 mismatches").count(), built_in().len(), "{scene}: {out}");
    }
}

#[test]
fn real_mesh_agrees() {
    // The 10k-triangle bunny with vertex normals, in a scene of its own.
    let dir = crate::support::scratch("crossval-bunny");
    std::fs::write(dir.join("bunny.xml"), crate::support::bunny10k_scene(64, 64)).unwrap();
    let out = crossval_cli(&dir.join("bunny.xml"), "20000");
    assert_eq!(out.matches(": 0 mismatches").count(), built_in().len(), "{out}");
}

/// Builds the accelerators over `geometry` and checks they agree on `rays`.
fn agree(geometry: &Geometry, kinds: &[AccelKind], rays: &[Ray]) {
    let rays: Vec<(RayKind, Ray)> = rays.iter().map(|r| (RayKind::Random, *r)).collect();
    let naive = accel::build(AccelKind::Naive, geometry, None).unwrap();
    for &kind in kinds {
        let other = accel::build(kind, geometry, None).unwrap();
        let report = compare(geometry, &naive, &other, &rays);
        assert_eq!(report.grazes, 0, "{kind:?}: no grazes on a scene without instances: {report:?}");
        assert_eq!(report.mismatches(), 0, "{kind:?}: {report:?}");
    }
    // And the adversarial rays do hit something, so the agreement means something.
    let hits = rays.iter().filter(|(_, r)| naive.intersect(r).is_some()).count();
    assert!(hits * 2 > rays.len(), "only {hits} of {} rays hit", rays.len());
}

fn mesh(shape: Mesh) -> Shape {
    Shape::Mesh(shape)
}

#[test]
fn adversarial_rays_agree() {
    let cube = cuboid_mesh(Vec3::splat(-1.0), Vec3::splat(1.0)).unwrap();
    // A fan with degenerate (zero-area) triangles mixed in.
    let fan = MeshArrays {
        positions: vec![
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(3.0, 2.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 3, 1], [2, 2, 2], [0, 1, 3]],
        ..MeshArrays::default()
    }
    .finish()
    .unwrap();
    let sphere = Sphere { center: Vec3::new(0.0, 4.0, 0.0), radius: 1.0, transform: Transform::IDENTITY };
    let geometry = Geometry { shapes: vec![mesh(cube.clone()), mesh(fan), Shape::Spheres(vec![sphere])] };

    let mut rays = Vec::new();
    // Rays inside a face's plane meet the face along a segment and the adjacent face on
    // its edge: a degenerate case where Embree reports a miss and ray2's watertight test
    // (closed edges) a hit. Both readings are defensible, so these rays only check the BVH
    // against the oracle that shares its triangle test.
    let mut in_plane = Vec::new();
    // Through the cube's edges and vertices, from all around.
    for corner in cube.positions() {
        for &from in &[Vec3::new(5.0, 3.0, 7.0), Vec3::new(-6.0, 2.0, -1.0), Vec3::new(0.5, -8.0, 0.25)] {
            rays.push(Ray::new(from, *corner * 0.999 - from));
            rays.push(Ray::new(from, *corner * 0.5 - from)); // through a face's shared diagonal
        }
    }
    for k in 0..3 {
        for s in [-1.0f32, 1.0] {
            // Axis-parallel rays, some exactly along a face plane.
            let mut o = Vec3::splat(0.3);
            o[k] = 10.0 * s;
            let mut d = Vec3::ZERO;
            d[k] = -s;
            rays.push(Ray::new(o, d));
            let mut on_plane = o;
            on_plane[(k + 1) % 3] = 1.0;
            in_plane.push(Ray::new(on_plane, d));
        }
    }
    // Rays starting on a surface: the cube's top and the sphere's equator, outwards/inwards.
    rays.push(Ray::new(Vec3::new(0.2, 1.0, 0.3), Vec3::new(0.1, 1.0, 0.0)));
    rays.push(Ray::new(Vec3::new(0.2, 1.0, 0.3), Vec3::new(0.1, -1.0, 0.0)));
    rays.push(Ray::new(Vec3::new(1.0, 4.0, 0.0), Vec3::X));
    rays.push(Ray::new(Vec3::new(1.0, 4.0, 0.0), -Vec3::X));
    // Through the fan's shared edge and the degenerate triangles' location.
    for x in [3.0f32, 3.5, 4.0, 4.5] {
        rays.push(Ray::new(Vec3::new(x, 0.0, 5.0), -Vec3::Z));
        rays.push(Ray::new(Vec3::new(x, 1e-7, -5.0), Vec3::new(0.0, 0.0, 1.0)));
    }
    agree(&geometry, &built_in(), &rays);
    agree(&geometry, &[AccelKind::Bvh], &in_plane);
}

/// A scene with the 5k-triangle bunny placed three times by groups.
fn bunnies(mesh_b: &std::path::Path) -> String {
    let a = conformance_dir().join("meshes/bunnyNV.obj");
    let place = |t: &str, r: &str, m: &std::path::Path| {
        format!(
            "<surface type=\"Group\"><rotate>{r}</rotate><translate>{t}</translate>\
             <surface type=\"Mesh\"><data>{}</data></surface></surface>",
            m.display()
        )
    };
    format!(
        "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 0.5 4</viewPoint><viewDir>0 -0.1 -1</viewDir>\
         <viewWidth>1.2</viewWidth><viewHeight>1.2</viewHeight></camera><image>64 64</image>\
         <light><position>2 3 4</position><intensity>20 20 20</intensity></light>\
         <surface type=\"Box\"><minPt>-3 -1.2 -3</minPt><maxPt>3 -1 3</maxPt></surface>{}{}{}</scene>",
        place("-1.2 0 0", "0 30 0", &a),
        place("0 0 -0.5", "10 0 0", &a),
        place("1.2 0 0", "0 -60 5", mesh_b),
    )
}

#[test]
fn instances_agree_with_the_oracle_and_with_flattened_copies() {
    let dir = crate::support::scratch("instances");
    let bunny = conformance_dir().join("meshes/bunnyNV.obj");
    // All three share one mesh file: three instances.
    std::fs::write(dir.join("shared.xml"), bunnies(&bunny)).unwrap();
    let shared = ray2::scene::Scene::load(&dir.join("shared.xml")).unwrap();
    let instances: Vec<_> = shared
        .geometry
        .shapes
        .iter()
        .filter_map(|s| if let Shape::Instance(i) = s { Some(i) } else { None })
        .collect();
    assert_eq!(instances.len(), 3);
    assert!(std::sync::Arc::ptr_eq(&instances[0].mesh, &instances[2].mesh), "one mesh in memory");
    let out = crossval_cli(&dir.join("shared.xml"), "5000");
    assert!(out.contains(&crossval_line()), "{out}");
    assert_eq!(out.matches(": 0 mismatches").count(), built_in().len(), "{out}");

    // The third from a copy of the file: two instances and one world-space mesh. Renders agree.
    std::fs::copy(&bunny, dir.join("copy.obj")).unwrap();
    std::fs::write(dir.join("copied.xml"), bunnies(&dir.join("copy.obj"))).unwrap();
    let copied = ray2::scene::Scene::load(&dir.join("copied.xml")).unwrap();
    assert_eq!(copied.geometry.shapes.iter().filter(|s| matches!(s, Shape::Instance(_))).count(), 2);
    for kind in built_in() {
        let a = crate::support::render_file(&dir.join("shared.xml"), kind).to_rgb8().unwrap();
        let b = crate::support::render_file(&dir.join("copied.xml"), kind).to_rgb8().unwrap();
        let off = a.iter().zip(&b).filter(|(x, y)| x.abs_diff(**y) > 1).count();
        assert!(off * 1000 < a.len(), "{kind:?}: {off} of {} channels differ", a.len());
    }
}

/// Rays answered together get the answers they get one at a time: exactly from Embree
/// (its ray streams), and from the BVH (its packets) up to ties and box-boundary grazes
/// ([`ray2::crossval::batch_report`]); camera, random, secondary and shadow rays of scenes
/// with meshes, spheres (user geometry), instances and coincident surfaces, with rays
/// Embree must not see mixed in.
#[test]
fn rays_answered_together_get_the_answers_they_get_one_at_a_time() {
    for name in ["ray1/bunny-norms", "ray2/groups", "ray2/glass-ball"] {
        let path = conformance_dir().join(format!("scenes/{name}.xml"));
        let scene = ray2::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let naive = accel::build(AccelKind::Naive, &scene.geometry, None).unwrap();
        let mut kinds = ray2::crossval::ray_sets(&scene, &naive, 3000, 7).unwrap();
        // Not finite, and zero: refused before Embree, answered as misses.
        for k in [5, 77, 1000] {
            kinds[k].1.dir = Vec3::new(f32::NAN, 0.0, 1.0);
            kinds[k + 1].1.dir = Vec3::ZERO;
        }
        let rays: Vec<Ray> = kinds.iter().map(|&(_, r)| r).collect();
        for kind in built_in() {
            let a = accel::build(kind, &scene.geometry, None).unwrap();
            let mut hits = vec![None; rays.len()];
            a.intersect_all(&rays, &mut hits);
            let mut blocked = vec![false; rays.len()];
            a.occluded_all(&rays, &mut blocked);
            if kind == AccelKind::Bvh {
                let report = ray2::crossval::batch_report(&scene.geometry, &a, &kinds);
                assert_eq!(report.mismatches(), 0, "{name}: {report:?}");
            } else {
                for (k, ray) in rays.iter().enumerate() {
                    assert_eq!(hits[k], a.intersect(ray), "{name} {kind:?}: ray {k} {ray:?}");
                    assert_eq!(blocked[k], a.occluded(ray), "{name} {kind:?}: ray {k} {ray:?}");
                }
            }
            assert!(hits.iter().filter(|h| h.is_some()).count() > rays.len() / 4, "{name}: too few hits");
            let refused = if kind == AccelKind::Embree { 4 * 6 } else { 0 };
            assert_eq!(a.rejected_rays(), refused, "{name} {kind:?}");
        }
    }
}

/// The fast builds (Morton-code BVHs, chosen for renders with few rays per triangle) and
/// the compact layouts (chosen when memory is short) of both accelerators answer as their
/// full builds do: no mismatch against the oracle on meshes, quadrics and instances, with
/// every ray kind.
#[test]
fn fast_builds_and_compact_layouts_agree_with_the_oracle() {
    use accel::{BuildMode, BuildQuality};
    let dir = crate::support::scratch("crossval-fast-build");
    std::fs::write(dir.join("shared.xml"), bunnies(&conformance_dir().join("meshes/bunnyNV.obj"))).unwrap();
    let scenes = [
        conformance_dir().join("scenes/ray1/bunny-norms.xml"),
        conformance_dir().join("scenes/ray2/groups.xml"),
        conformance_dir().join("scenes/ray2/glass-ball.xml"),
        dir.join("shared.xml"),
    ];
    let modes = [
        BuildMode { quality: BuildQuality::Fast, compact: false },
        BuildMode { quality: BuildQuality::Fast, compact: true },
        BuildMode { quality: BuildQuality::Full, compact: true },
    ];
    for path in &scenes {
        let scene = ray2::scene::Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        let naive = accel::build(AccelKind::Naive, &scene.geometry, None).unwrap();
        let rays = ray2::crossval::ray_sets(&scene, &naive, 5000, 11).unwrap();
        // The first accelerator's fast build against the oracle, every other build against
        // that one (the oracle is slow; ties between triangles are allowed either way).
        let kinds = built_in();
        let first = accel::build_with_mode(kinds[0], &scene.geometry, None, modes[0]).unwrap();
        let report = compare(&scene.geometry, &naive, &first, &rays);
        assert_eq!(report.mismatches(), 0, "{} {:?} {:?}: {report:?}", path.display(), kinds[0], modes[0]);
        let hits = rays.iter().filter(|(_, r)| first.intersect(r).is_some()).count();
        assert!(hits * 4 > rays.len(), "{}: only {hits} hits", path.display());
        for kind in kinds {
            for mode in modes {
                let accel = accel::build_with_mode(kind, &scene.geometry, None, mode).unwrap();
                let report = compare(&scene.geometry, &first, &accel, &rays);
                assert_eq!(report.mismatches(), 0, "{} {kind:?} {mode:?}: {report:?}", path.display());
            }
        }
    }
}
