//! The BVH against the naive scan (the oracle) on random and degenerate inputs, with
//! [`Bvh::validate`] after every build.

use super::{Bvh, Tree, NO_PRIM};
use crate::accel::{Accel, BuildMode, BuildQuality, Naive};
use crate::geometry::{Geometry, Instance, Mesh, MeshArrays, Shape, Sphere, Transform};
use crate::math::{Affine3A, Vec3};
use crate::ray::Ray;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

fn point(rng: &mut Pcg64Mcg, scale: f32) -> Vec3 {
    Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)) * scale
}

/// A mesh of separate triangles (three positions each).
fn soup(triangles: &[[Vec3; 3]]) -> Mesh {
    MeshArrays {
        positions: triangles.iter().flatten().copied().collect(),
        triangles: (0..triangles.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect(),
        ..MeshArrays::default()
    }
    .finish()
    .unwrap()
}

/// Rays from around the scene through it and from inside it, in random directions.
fn rays(rng: &mut Pcg64Mcg, n: usize, scale: f32) -> Vec<Ray> {
    (0..n)
        .map(|k| {
            let origin = point(rng, if k % 2 == 0 { 3.0 * scale } else { scale });
            let dir = if k % 3 == 0 { point(rng, scale) - origin } else { point(rng, 1.0) };
            Ray::new(origin, dir)
        })
        .collect()
}

/// Builds the BVH over `geometry`, validates it, and checks that every ray finds what the
/// naive scan finds: the same closest `t` (the same primitive test runs in both, so
/// exactly), the same primitive unless another one lies at that same `t`, and the same
/// occlusion answer.
/// Every build mode: both builders, both leaf layouts.
pub const MODES: [BuildMode; 4] = [
    BuildMode { quality: BuildQuality::Full, compact: false },
    BuildMode { quality: BuildQuality::Full, compact: true },
    BuildMode { quality: BuildQuality::Fast, compact: false },
    BuildMode { quality: BuildQuality::Fast, compact: true },
];

fn agrees(geometry: &Geometry, rays: &[Ray]) {
    let naive = Naive::new(geometry.clone()).unwrap();
    let expected: Vec<_> = rays.iter().map(|r| (naive.intersect(r), naive.occluded(r))).collect();
    for mode in MODES {
        let bvh = Bvh::new(geometry, mode).unwrap();
        bvh.validate(geometry).unwrap_or_else(|e| panic!("{mode:?}: {e}"));
        for (k, (ray, &(n, occluded))) in rays.iter().zip(&expected).enumerate() {
            match (bvh.intersect(ray), n) {
                (Some(b), Some(n)) => {
                    assert_eq!(b.t, n.t, "{mode:?} ray {k}: {ray:?}");
                    if (b.geom, b.prim) != (n.geom, n.prim) {
                        let at_t = Ray { t_min: n.t, t_max: n.t, ..*ray };
                        let other = &geometry.shapes[b.geom as usize];
                        assert!(
                            other.intersect(b.prim as usize, &at_t).is_some(),
                            "{mode:?} ray {k}: another primitive"
                        );
                    }
                }
                (b, n) => assert_eq!(b.is_some(), n.is_some(), "{mode:?} ray {k}: {ray:?}"),
            }
            assert_eq!(bvh.occluded(ray), occluded, "{mode:?} ray {k}: occlusion");
        }
    }
}

fn meshes(meshes: Vec<Mesh>) -> Geometry {
    Geometry { shapes: meshes.into_iter().map(Shape::Mesh).collect() }
}

#[test]
fn random_soups_agree_with_the_oracle() {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    for n in [1, 2, 3, 4, 5, 9, 33, 1000, 5000] {
        let tris: Vec<[Vec3; 3]> = (0..n)
            .map(|_| {
                let c = point(&mut rng, 1.0);
                [c + point(&mut rng, 0.2), c + point(&mut rng, 0.2), c + point(&mut rng, 0.2)]
            })
            .collect();
        agrees(&meshes(vec![soup(&tris)]), &rays(&mut rng, 2000, 1.0));
    }
}

#[test]
fn coinciding_centroids_duplicates_and_mixed_sizes_agree() {
    let mut rng = Pcg64Mcg::seed_from_u64(8);
    // 2000 triangles rotated about one point: every centroid is the same.
    let star: Vec<[Vec3; 3]> = (0..2000)
        .map(|_| {
            let (a, b) = (point(&mut rng, 1.0), point(&mut rng, 1.0));
            [a, b, -(a + b)]
        })
        .collect();
    agrees(&meshes(vec![soup(&star)]), &rays(&mut rng, 1000, 1.0));
    // 10⁵ copies of one triangle.
    let one = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
    agrees(&meshes(vec![soup(&vec![one; 100_000])]), &rays(&mut rng, 300, 1.0));
    // One huge triangle among many tiny ones.
    let mut mixed: Vec<[Vec3; 3]> = (0..3000)
        .map(|_| {
            let c = point(&mut rng, 1.0);
            [c, c + point(&mut rng, 1e-3), c + point(&mut rng, 1e-3)]
        })
        .collect();
    mixed.push([Vec3::new(-1e4, -1e4, 0.1), Vec3::new(1e4, -1e4, 0.1), Vec3::new(0.0, 1e4, 0.1)]);
    agrees(&meshes(vec![soup(&mixed)]), &rays(&mut rng, 2000, 1.0));
    // Zero-area triangles (points and segments).
    let flat: Vec<[Vec3; 3]> = (0..500)
        .map(|k| {
            let (a, b) = (point(&mut rng, 1.0), point(&mut rng, 1.0));
            if k % 2 == 0 {
                [a, a, a]
            } else {
                [a, b, (a + b) * 0.5]
            }
        })
        .collect();
    agrees(&meshes(vec![soup(&flat)]), &rays(&mut rng, 1000, 1.0));
}

/// Two triangles, the square `[-h, h]²` at height `y` (a floor).
fn floor(h: f32, y: f32) -> Mesh {
    let c = |x: f32, z: f32| Vec3::new(x, y, z);
    soup(&[[c(-h, -h), c(h, -h), c(h, h)], [c(-h, -h), c(h, h), c(-h, h)]])
}

#[test]
fn many_meshes_agree_with_the_oracle() {
    let mut rng = Pcg64Mcg::seed_from_u64(13);
    // More meshes than the fast build splits by SAH (one-triangle ones among them), then
    // fewer, each time with a floor around them.
    for count in [2 * super::morton::SAH_GROUPS, 5] {
        let mut parts: Vec<Mesh> = (0..count)
            .map(|k| {
                let c = point(&mut rng, 1.0);
                let tris: Vec<[Vec3; 3]> =
                    (0..1 + k % 7 * 9).map(|_| [0, 1, 2].map(|_| c + point(&mut rng, 0.1))).collect();
                soup(&tris)
            })
            .collect();
        parts.push(floor(10.0, -1.0));
        agrees(&meshes(parts), &rays(&mut rng, 2000, 1.0));
    }
}

#[test]
fn the_fast_build_keeps_a_detailed_model_apart_from_its_floor() {
    // A finely tessellated globe on a floor ten times its size (a mesh of its own): on one
    // lattice over both, the floor's triangles fall among the globe's and widen its
    // subtrees' boxes to the floor's size.
    let geometry = meshes(vec![globe(100, 200), floor(10.0, -1.0)]);
    let cost = |quality| Bvh::new(&geometry, BuildMode { quality, compact: false }).unwrap().sah_cost();
    let (fast, full) = (cost(BuildQuality::Fast), cost(BuildQuality::Full));
    assert!(fast < 1.05 * full, "the fast build's SAH cost is {fast:.2}, the full build's {full:.2}");
}

#[test]
fn the_fast_builds_tree_is_nearly_as_good_as_the_full_builds_on_a_scanned_mesh() {
    // The bunny's scan (a fetched asset): with Morton splits down to its leaves the fast
    // build's tree cost 1.39 times the full build's by SAH (24.8 against 17.9, at
    // 6ddb0b1); its SAH treelets bring it within a few per cent.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/bunny.obj");
    let (mesh, _) = crate::scene::load_mesh(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run scripts/fetch-assets)", path.display()));
    let geometry = meshes(vec![mesh]);
    let cost = |quality| Bvh::new(&geometry, BuildMode { quality, compact: true }).unwrap().sah_cost();
    let (fast, full) = (cost(BuildQuality::Fast), cost(BuildQuality::Full));
    assert!(fast < 1.05 * full, "the fast build's SAH cost is {fast:.2}, the full build's {full:.2}");
}

#[test]
fn quadrics_instances_and_meshes_together_agree() {
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    let spheres = (0..300)
        .map(|_| Sphere {
            center: point(&mut rng, 1.0),
            radius: rng.gen_range(0.01..0.1),
            transform: Transform::IDENTITY,
        })
        .collect();
    let tris: Vec<[Vec3; 3]> = (0..200)
        .map(|_| {
            let c = point(&mut rng, 0.3);
            [c + point(&mut rng, 0.1), c + point(&mut rng, 0.1), c + point(&mut rng, 0.1)]
        })
        .collect();
    let shared = Arc::new(soup(&tris));
    let instance =
        |m: Affine3A| Shape::Instance(Instance { mesh: Arc::clone(&shared), transform: Transform::new(m) });
    let geometry = Geometry {
        shapes: vec![
            Shape::Spheres(spheres),
            instance(Affine3A::from_translation(Vec3::new(0.5, 0.0, 0.0))),
            instance(Affine3A::from_rotation_y(1.0) * Affine3A::from_scale(Vec3::splat(2.0))),
            Shape::Mesh(soup(&tris[..50])),
        ],
    };
    agrees(&geometry, &rays(&mut rng, 3000, 1.0));
}

#[test]
fn an_empty_scene_and_a_single_triangle_are_valid() {
    for mode in MODES {
        let empty = Bvh::new(&Geometry::default(), mode).unwrap();
        empty.validate(&Geometry::default()).unwrap();
        assert!(empty.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    }
    let one = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
    let mut rng = Pcg64Mcg::seed_from_u64(10);
    agrees(&meshes(vec![soup(&[one])]), &rays(&mut rng, 500, 1.0));
}

#[test]
fn validate_catches_corruption() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let tris: Vec<[Vec3; 3]> = (0..500).map(|_| [0, 1, 2].map(|_| point(&mut rng, 1.0))).collect();
    let geometry = meshes(vec![soup(&tris)]);
    let corrupt = |mode: BuildMode, f: &dyn Fn(&mut Bvh)| {
        let mut bvh = Bvh::new(&geometry, mode).unwrap();
        f(&mut bvh);
        bvh.validate(&geometry).expect_err(&format!("{mode:?}: corruption not caught"))
    };
    for mode in MODES {
        // Root lane 0's box cut to nothing along x: its child sticks out.
        let shrink = corrupt(mode, &|b| match &mut b.tree {
            Tree::Wide { nodes, .. } => nodes[0].planes[1][0] = nodes[0].planes[0][0] - 0.5,
            Tree::Lean { nodes, .. } => nodes[0].q[0][0] = 255,
        });
        assert!(shrink.contains("sticks out"), "{shrink}");
        let lanes = corrupt(mode, &|b| match &mut b.tree {
            Tree::Wide { nodes, .. } => nodes[0].order[3] = 0,
            Tree::Lean { nodes, .. } => nodes[0].lanes = 9,
        });
        assert!(lanes.contains(if mode.compact { "uses 9 lanes" } else { "permutation" }), "{lanes}");
        let twice = corrupt(mode, &|b| match &mut b.tree {
            Tree::Wide { leaves, .. } => {
                (leaves[1].geom[0], leaves[1].prim[0]) = (leaves[0].geom[0], leaves[0].prim[0])
            }
            Tree::Lean { order, .. } => order[1] = order[0],
        });
        assert!(twice.contains("two leaves"), "{twice}");
        // The last triangle of a leaf of several dropped: its corners still hit (a copy),
        // or it is in no leaf (lean).
        let lost = corrupt(mode, &|b| match &mut b.tree {
            Tree::Wide { leaves, .. } => {
                let leaf = leaves.iter_mut().find(|l| l.prim[1] != NO_PRIM).unwrap();
                let last = leaf.prim.iter().rposition(|&p| p != NO_PRIM).unwrap();
                leaf.prim[last] = NO_PRIM;
            }
            Tree::Lean { nodes, .. } => {
                let r = nodes
                    .iter_mut()
                    .flat_map(|n| n.child.iter_mut())
                    .find(|r| **r & super::wide::LEAF != 0 && super::quantized::range_of(**r).1 > 1);
                let r = r.unwrap();
                let (first, count) = super::quantized::range_of(*r);
                *r = super::quantized::range_reference(first as u32, count as u32 - 1);
            }
        });
        let expected = if mode.compact { "is in no leaf" } else { "padding lanes that could hit" };
        assert!(lost.contains(expected), "{mode:?}: {lost}");
    }
}

#[test]
fn the_lean_structure_check_counts_order_positions() {
    let mut rng = Pcg64Mcg::seed_from_u64(13);
    let tris: Vec<[Vec3; 3]> = (0..500).map(|_| [0, 1, 2].map(|_| point(&mut rng, 1.0))).collect();
    let geometry = meshes(vec![soup(&tris)]);
    let mode = BuildMode { quality: BuildQuality::Fast, compact: true };
    let broken = |f: &dyn Fn(&mut [super::QNode], &mut [u32])| {
        let mut bvh = Bvh::new(&geometry, mode).unwrap();
        let Tree::Lean { nodes, order } = &mut bvh.tree else { panic!("the lean form") };
        f(nodes, order);
        (bvh.validate_structure(&geometry), bvh.validate(&geometry))
    };
    assert!(matches!(broken(&|_, _| {}), (Ok(()), Ok(()))));
    // A duplicate id traces safely (the file's checksum vouches for a permutation); the
    // full check finds it.
    let (structure, full) = broken(&|_, order| order[1] = order[0]);
    assert!(structure.is_ok() && full.unwrap_err().contains("two leaves"));
    let (structure, _) = broken(&|_, order| order[7] = 500);
    assert!(structure.unwrap_err().contains("names primitive 500, which does not exist"));
    // A leaf's range grown over the next position, which another leaf holds.
    let (structure, _) = broken(&|nodes, _| {
        let r = nodes.iter_mut().flat_map(|n| n.child.iter_mut()).find(|r| {
            **r & super::wide::LEAF != 0 && {
                let (first, count) = super::quantized::range_of(**r);
                count < 4 && first + count < 500
            }
        });
        let r = r.unwrap();
        let (first, count) = super::quantized::range_of(*r);
        *r = super::quantized::range_reference(first as u32, count as u32 + 1);
    });
    assert!(structure.unwrap_err().contains("is in two leaves"));
}

/// A deliberate bug in the traversal, switched on per BVH by the mutation test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mutation {
    None,
    /// The triangle test reports `t` 0.1 % too far.
    TriangleFar,
    /// The triangle test misses within 1 % (in barycentric terms) of the edges.
    TriangleShrunk,
    /// The slab test narrows the exit distances by 0.1 % instead of widening them.
    SlabNarrow,
    /// The ordered push files a child under the entry distance of the lane in its order
    /// slot (a lane/slot mix-up).
    OrderSlot,
}

impl Mutation {
    pub fn widen(self) -> f32 {
        if self == Mutation::SlabNarrow {
            0.999
        } else {
            super::traverse::WIDEN
        }
    }

    pub fn entry(self, near: &[f32; 8], lane: usize, slot: usize) -> f32 {
        near[if self == Mutation::OrderSlot { slot } else { lane }]
    }

    pub fn triangles(self, mut hits: crate::geometry::Hits4) -> crate::geometry::Hits4 {
        match self {
            Mutation::TriangleFar => hits.t *= 1.001,
            Mutation::TriangleShrunk => {
                for l in 0..4 {
                    let (_, [u, v], _) = hits.lane(l);
                    if u.min(v).min(1.0 - u - v) < 0.01 {
                        hits.mask &= !(1 << l);
                    }
                }
            }
            _ => {}
        }
        hits
    }
}

/// A closed UV sphere of radius 1 (`rings × segments` quads, two triangles each, shared
/// edges and poles): a mesh whose rays meet edges and vertices as a scanned mesh's do.
fn globe(rings: u32, segments: u32) -> Mesh {
    let mut positions = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()));
        }
    }
    let at = |r: u32, s: u32| r * segments + s % segments;
    let triangles = (0..rings)
        .flat_map(|r| {
            (0..segments).flat_map(move |s| {
                [[at(r, s), at(r + 1, s), at(r + 1, s + 1)], [at(r, s), at(r + 1, s + 1), at(r, s + 1)]]
            })
        })
        .collect();
    MeshArrays { positions, triangles, ..MeshArrays::default() }.finish().unwrap()
}

#[test]
fn crossval_catches_each_small_break_of_the_bvh() {
    use crate::crossval::{compare, random_ray, RayKind};
    let mut rng = Pcg64Mcg::seed_from_u64(12);
    // Behind the globe's front, small triangles at every depth: the children a ray skips
    // by their entry distance matter.
    let inside: Vec<[Vec3; 3]> = (0..2000)
        .map(|_| {
            let c = point(&mut rng, 0.6);
            [c + point(&mut rng, 0.05), c + point(&mut rng, 0.05), c + point(&mut rng, 0.05)]
        })
        .collect();
    let geometry = meshes(vec![globe(40, 80), soup(&inside)]);
    let naive = Naive::new(geometry.clone()).unwrap();
    let mut rays: Vec<(RayKind, Ray)> = (0..3000)
        .map(|_| (RayKind::Random, random_ray(&mut rng, Vec3::splat(-1.5), Vec3::splat(1.5))))
        .collect();
    rays.extend((0..3000).map(|_| {
        let (eye, target) = (point(&mut rng, 1.0).normalize() * 4.0, point(&mut rng, 0.9));
        (RayKind::Camera, Ray::new(eye, target - eye))
    }));
    // Checked against the oracle, the first mode's BVH is the (much faster) reference.
    let reference = Bvh::new(&geometry, MODES[0]).unwrap();
    assert_eq!(compare(&geometry, &naive, &reference, &rays).mismatches(), 0);
    for mode in MODES {
        let mut bvh = Bvh::new(&geometry, mode).unwrap();
        assert_eq!(compare(&geometry, &reference, &bvh, &rays).mismatches(), 0, "{mode:?}");
        for mutation in
            [Mutation::TriangleFar, Mutation::TriangleShrunk, Mutation::SlabNarrow, Mutation::OrderSlot]
        {
            bvh.mutation = mutation;
            let found = compare(&geometry, &reference, &bvh, &rays).mismatches();
            assert!(found > 0, "{mode:?}: {mutation:?} went unnoticed");
            eprintln!("{mode:?}: {mutation:?}: {found} mismatches in {} rays", rays.len());
        }
    }
}

/// Coherent rays as a render makes them, in the order it traces them: camera rays through
/// a grid of pixels, row by row; shadow rays from their hits to a light; and rays along an
/// axis (zero direction components) through the globe's vertices, where six triangles tie.
fn coherent_rays(bvh: &Bvh) -> Vec<Ray> {
    let eye = Vec3::new(0.3, 0.2, 4.0);
    let camera: Vec<Ray> = (0..96 * 96)
        .map(|k| {
            let target = Vec3::new((k % 96) as f32 / 40.0 - 1.2, (k / 96) as f32 / 40.0 - 1.2, 0.0);
            Ray::new(eye, target - eye)
        })
        .collect();
    let light = Vec3::new(2.0, 3.0, 3.0);
    let shadows = camera
        .iter()
        .filter_map(|r| bvh.intersect(r).map(|h| (r.origin + h.t * r.dir, light)))
        .map(|(p, light)| Ray { t_min: 1e-3, t_max: 1.0, ..Ray::new(p, light - p) });
    let globe = globe(40, 80);
    let axial = (0..globe.positions().len()).map(|v| {
        let p = globe.positions()[v];
        Ray::new(Vec3::new(p.x, p.y, 3.0), Vec3::new(0.0, 0.0, -1.0))
    });
    camera.iter().copied().chain(shadows).chain(axial).collect()
}

#[test]
fn packets_answer_as_single_rays_do() {
    use crate::crossval::{batch_report, RayKind};
    let mut rng = Pcg64Mcg::seed_from_u64(13);
    let inside: Vec<[Vec3; 3]> = (0..3000)
        .map(|_| {
            let c = point(&mut rng, 0.7);
            [c + point(&mut rng, 0.05), c + point(&mut rng, 0.05), c + point(&mut rng, 0.05)]
        })
        .collect();
    let spheres = (0..50)
        .map(|_| Sphere { center: point(&mut rng, 1.2), radius: 0.1, transform: Transform::IDENTITY })
        .collect();
    let geometry = Geometry {
        shapes: vec![Shape::Mesh(globe(40, 80)), Shape::Mesh(soup(&inside)), Shape::Spheres(spheres)],
    };
    for mode in MODES {
        let bvh = Bvh::new(&geometry, mode).unwrap();
        let rays: Vec<_> = coherent_rays(&bvh).into_iter().map(|r| (RayKind::Camera, r)).collect();
        let report = batch_report(&geometry, &bvh, &rays);
        assert_eq!(report.mismatches(), 0, "{mode:?}: {report:?}");
        // Most rays hit; grazes (a hit the packet's other order of visits let in at its
        // box's boundary) are rare. Ties (the axial rays' shared vertices) go to the first
        // found, which the order decides.
        let hits = rays.iter().filter(|(_, r)| bvh.intersect(r).is_some()).count();
        assert!(hits > rays.len() / 2, "{mode:?}: {hits} hits of {}", rays.len());
        assert!(report.grazes < rays.len() / 1000, "{mode:?}: {report:?}");
        eprintln!("{mode:?}: {} rays, {} ties, {} grazes", rays.len(), report.ties, report.grazes);
    }
}
