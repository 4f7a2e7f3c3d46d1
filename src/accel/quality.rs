//! How thoroughly the acceleration structure is built, chosen by how many rays will use it,
//! and how compactly, chosen by the memory it may take.

use crate::geometry::{Geometry, PerMesh, Shape};
use std::convert::Infallible;

/// How much the build may spend to make each ray cheaper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildQuality {
    /// Embree's low quality: a two-level build with a Morton-code BVH per mesh, much quicker
    /// than the SAH build on a large mesh, its rays somewhat slower (BENCHMARKS.md). The
    /// in-house BVH's linear (Morton-code) build.
    Fast,
    /// Embree's medium quality (binned SAH), its default; the in-house BVH's binned SAH.
    Full,
}

/// How an accelerator is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildMode {
    pub quality: BuildQuality,
    /// The compact layout: Embree's `RTC_SCENE_FLAG_COMPACT` (leaves index the mesh's
    /// vertex array, smaller nodes), the in-house BVH's leaves of triangle ids (corners read
    /// from the mesh): about half the memory, rays slower.
    pub compact: bool,
}

impl From<BuildQuality> for BuildMode {
    fn from(quality: BuildQuality) -> BuildMode {
        BuildMode { quality, compact: false }
    }
}

/// Camera rays per built primitive below which [`BuildQuality::Fast`] is chosen.
///
/// The fast build saves build time and costs render time (its tree traces somewhat
/// slower), so it pays while the image has few rays per primitive: on the 871k-triangle
/// dragon (`ray2 bench scenes/dragon.xml`, figures in BENCHMARKS.md) the break-even is at
/// several camera rays per triangle. The threshold sits well below it, so that scenes with
/// many secondary rays per camera ray (glass, reflections, soft shadows) keep the full
/// build.
pub const FAST_BELOW_CAMERA_RAYS_PER_PRIMITIVE: u64 = 2;

impl BuildQuality {
    /// [`BuildQuality::Fast`] when `camera_rays` (the whole image's, whatever part of it is
    /// rendered, so that every tile of an image gets the same structure and the same
    /// answers) are fewer than `FAST_BELOW_CAMERA_RAYS_PER_PRIMITIVE` per primitive built;
    /// [`BuildQuality::Full`] otherwise.
    pub fn for_render(camera_rays: u64, geometry: &Geometry) -> BuildQuality {
        if camera_rays < FAST_BELOW_CAMERA_RAYS_PER_PRIMITIVE.saturating_mul(built_primitives(geometry)) {
            BuildQuality::Fast
        } else {
            BuildQuality::Full
        }
    }
}

/// The primitives a build goes over: every shape's, with a mesh shared by instances
/// counted once (its structure is built once).
pub fn built_primitives(geometry: &Geometry) -> u64 {
    let mut shared = PerMesh::default();
    let mut count = 0u64;
    for shape in &geometry.shapes {
        match shape {
            Shape::Instance(i) => {
                let Ok(_) = shared.get_or_make(&i.mesh, |m| Ok::<_, Infallible>(m.triangles().len() as u64));
            }
            _ => count += shape.len() as u64,
        }
    }
    count + shared.made().sum::<u64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{cuboid_mesh, Instance, Mesh, Transform};
    use crate::math::Vec3;
    use std::sync::Arc;

    #[test]
    fn few_camera_rays_per_primitive_get_the_fast_build() {
        let cube = cuboid_mesh(Vec3::ZERO, Vec3::ONE).unwrap(); // 12 triangles
        let geometry = Geometry { shapes: vec![Shape::Mesh(cube)] };
        assert_eq!(BuildQuality::for_render(23, &geometry), BuildQuality::Fast);
        assert_eq!(BuildQuality::for_render(24, &geometry), BuildQuality::Full);
        assert_eq!(BuildQuality::for_render(0, &Geometry::default()), BuildQuality::Full);
    }

    #[test]
    fn a_mesh_shared_by_instances_counts_once() {
        let mesh = Arc::new(cuboid_mesh(Vec3::ZERO, Vec3::ONE).unwrap());
        let instance = |mesh: &Arc<Mesh>| {
            Shape::Instance(Instance { mesh: Arc::clone(mesh), transform: Transform::IDENTITY })
        };
        let other = Arc::new(cuboid_mesh(Vec3::ONE, Vec3::splat(2.0)).unwrap());
        let geometry = Geometry { shapes: vec![instance(&mesh), instance(&mesh), instance(&other)] };
        assert_eq!(built_primitives(&geometry), 24);
    }
}
