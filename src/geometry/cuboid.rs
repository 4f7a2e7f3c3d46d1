//! The scene format's `Box`: an axis-aligned box in object space, as 12 triangles.
//!
//! ```xml
//! <surface type="Box"><minPt>-1 -1 -1</minPt><maxPt>1 1 1</maxPt></surface>
//! ```

use super::{Mesh, MeshArrays};
use crate::math::Vec3;

/// The box `[min, max]` as 8 corners and 12 triangles wound counter-clockwise seen from
/// outside, so every flat normal points out. Corner `i` takes `max` on axis k when bit k
/// of `i` is set. Fails only when memory cannot be had.
pub fn cuboid_mesh(min: Vec3, max: Vec3) -> Result<Mesh, String> {
    let positions = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    // Faces -x, +x, -y, +y, -z, +z as quads (a, b, c, d), counter-clockwise from outside.
    const QUADS: [[u32; 4]; 6] =
        [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
    let triangles = QUADS.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
    MeshArrays { positions, triangles, normals: None, uvs: None }.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_normals_point_outwards() {
        let m = cuboid_mesh(Vec3::splat(-1.0), Vec3::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(m.triangles().len(), 12);
        let centre = Vec3::new(0.0, 0.5, 1.0);
        for i in 0..12 {
            let [a, b, c] = m.corners(i);
            let mid = (a + b + c) / 3.0;
            let n = (b - a).cross(c - a).normalize();
            assert!(n.dot(mid - centre) > 0.0, "triangle {i}");
            // Axis-aligned: exactly one non-zero component.
            assert_eq!(n.abs().max_element(), 1.0);
        }
    }
}
