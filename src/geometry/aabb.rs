//! Axis-aligned bounding boxes.

use crate::math::{Affine3A, Vec3};

/// The box `[min, max]`; the empty box has `min = +∞`, `max = −∞`.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Zeroable)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    pub fn new(min: Vec3, max: Vec3) -> Aabb {
        Aabb { min, max }
    }

    /// The centre, `(min + max)/2`.
    pub fn centre(self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The smallest box holding both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb::new(self.min.min(o.min), self.max.max(o.max))
    }

    /// The smallest box holding `self` and `p`.
    pub fn grow(self, p: Vec3) -> Aabb {
        Aabb::new(self.min.min(p), self.max.max(p))
    }

    /// The world box of this object-space box under `m`: the bounds of its 8 transformed
    /// corners (exact for a box, conservative for what it bounds).
    pub fn transformed(self, m: &Affine3A) -> Aabb {
        (0..8).fold(Aabb::EMPTY, |acc, i| {
            let corner = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            acc.grow(m.transform_point3(corner))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_box_bounds_grow() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let r = b.transformed(&Affine3A::from_rotation_z(std::f32::consts::FRAC_PI_4));
        assert!((r.max.x - 2f32.sqrt()).abs() < 1e-6);
        assert!((r.max.z - 1.0).abs() < 1e-6);
    }
}
