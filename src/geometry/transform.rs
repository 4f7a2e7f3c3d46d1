//! An affine object-to-world transform with its inverse and normal matrix.

use crate::math::{Affine3A, Mat3A, Vec3};

/// `world_from_object` maps object points to world; normals map by the inverse transpose
/// of its linear part, `normal_from_object = (M₃ₓ₃⁻¹)ᵀ`, and are renormalized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub world_from_object: Affine3A,
    pub object_from_world: Affine3A,
    pub normal_from_object: Mat3A,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        world_from_object: Affine3A::IDENTITY,
        object_from_world: Affine3A::IDENTITY,
        normal_from_object: Mat3A::IDENTITY,
    };

    /// The transform of `world_from_object`, which must be invertible.
    pub fn new(world_from_object: Affine3A) -> Transform {
        Transform {
            world_from_object,
            object_from_world: world_from_object.inverse(),
            normal_from_object: world_from_object.matrix3.inverse().transpose(),
        }
    }

    /// Whether `m` can be inverted in f32 without losing the result: its linear part is
    /// not degenerate *relative to its size*, `|det M| > 1e-6·|m₀|·|m₁|·|m₂|` (the columns
    /// `mᵢ`; the ratio is the volume of the unit cube's image over that of a box with the
    /// same edge lengths, so any uniform scale passes and a flattening one fails), and
    /// the inverse is finite.
    pub fn is_invertible(m: &Affine3A) -> bool {
        let l = &m.matrix3;
        let edges = l.x_axis.length() * l.y_axis.length() * l.z_axis.length();
        let det = l.determinant();
        let inverse = m.inverse();
        edges.is_normal()
            && det.abs() > 1e-6 * edges
            && inverse.matrix3.is_finite()
            && inverse.translation.is_finite()
    }

    /// The world ray in object space: `o' = M⁻¹o`, `d' = M⁻¹d` (not renormalized, so the
    /// ray parameter `t` means the same point in both spaces).
    pub fn object_ray(&self, ray: &crate::ray::Ray) -> crate::ray::Ray {
        crate::ray::Ray {
            origin: self.object_from_world.transform_point3(ray.origin),
            dir: self.object_from_world.transform_vector3(ray.dir),
            ..*ray
        }
    }

    pub fn point(&self, p: Vec3) -> Vec3 {
        self.world_from_object.transform_point3(p)
    }

    /// A world-space unit normal from an object-space normal.
    pub fn normal(&self, n: Vec3) -> Vec3 {
        (self.normal_from_object * crate::math::Vec3A::from(n)).normalize().into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invertibility_is_relative_to_the_scale() {
        // A uniform scale of 1e-4 (det 1e-12) is a valid transform: it was refused.
        for s in [1e-4, 1e-9, 1.0, 1e4, 1e9] {
            assert!(Transform::is_invertible(&Affine3A::from_scale(Vec3::splat(s))), "{s}");
        }
        let rotated = Affine3A::from_rotation_y(0.7) * Affine3A::from_scale(Vec3::new(1e-3, 2.0, 5e2));
        assert!(Transform::is_invertible(&rotated));
        for bad in [
            Affine3A::from_scale(Vec3::new(0.0, 1.0, 1.0)),
            // Two axes nearly parallel: flattened, though no column is small.
            Affine3A::from_mat3(crate::math::Mat3::from_cols(Vec3::X, Vec3::new(1.0, 1e-9, 0.0), Vec3::Z)),
            Affine3A::from_scale(Vec3::splat(1e-20)),
            Affine3A::from_scale(Vec3::splat(1e30)),
        ] {
            assert!(!Transform::is_invertible(&bad), "{bad:?}");
        }
    }
}
