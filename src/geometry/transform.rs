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

    /// Whether the linear part can be inverted (no zero scale).
    pub fn is_invertible(m: &Affine3A) -> bool {
        let det = m.matrix3.determinant();
        det.is_finite() && det.abs() > 1e-12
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
