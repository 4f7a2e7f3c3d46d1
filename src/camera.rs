//! Cameras: a ray for each point `(U, V)` of the image, `(0, 0)` at the lower left.
//!
//! ```xml
//! <camera type="PerspectiveCamera">
//!   <viewPoint>5 4 3</viewPoint><viewDir>-5 -4 -3</viewDir><viewUp>0 1 0</viewUp>
//!   <projDistance>5</projDistance><viewWidth>2.5</viewWidth><viewHeight>2.5</viewHeight>
//! </camera>
//! ```
//! `ParallelCamera` (Ray 1: `OrthographicCamera`) takes the same fields but
//! `projDistance`, plus `projNormal` for an oblique projection (spec §3).

use crate::math::Vec3;
use crate::ray::Ray;

/// The fields common to both cameras, as written in the scene (spec §3 defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub view_point: Vec3,
    pub view_dir: Vec3,
    pub view_up: Vec3,
    pub proj_normal: Vec3,
    pub view_width: f32,
    pub view_height: f32,
    pub proj_distance: f32,
}

impl Default for View {
    fn default() -> View {
        View {
            view_point: Vec3::ZERO,
            view_dir: -Vec3::Z,
            view_up: Vec3::Y,
            proj_normal: Vec3::ZERO,
            view_width: 1.0,
            view_height: 1.0,
            proj_distance: 1.0,
        }
    }
}

/// Which projection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    Perspective,
    Parallel,
}

/// A camera with its orthonormal basis `(u, v, w)` precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub projection: Projection,
    pub view: View,
    u: Vec3,
    v: Vec3,
    dir: Vec3,
}

impl Camera {
    /// Builds the basis: `w = −normalize(viewDir)` (perspective) or the projection normal
    /// turned to face the viewer (parallel); `u = normalize(viewUp × w)`,
    /// `v = normalize(w × u)`.
    pub fn new(projection: Projection, view: View) -> Camera {
        let w = match projection {
            Projection::Perspective => -view.view_dir.normalize(),
            Projection::Parallel => {
                let pn = if view.proj_normal.length() == 0.0 { view.view_dir } else { view.proj_normal };
                let w = if pn.dot(view.view_dir) > 0.0 { -pn } else { pn };
                w.normalize()
            }
        };
        let u = view.view_up.cross(w).normalize();
        let v = w.cross(u).normalize();
        Camera { projection, view, u, v, dir: view.view_dir.normalize() }
    }

    /// The ray through image point `(U, V)` ∈ [0,1]²; `a = 2U − 1`, `b = 2V − 1`.
    /// Perspective: from `viewPoint` along
    /// `normalize(d·normalize(viewDir) + a·W/2·u + b·H/2·v)`. Parallel: from
    /// `viewPoint + a·W/2·u + b·H/2·v` along `normalize(viewDir)`.
    pub fn ray(&self, u: f32, v: f32) -> Ray {
        let a = 2.0 * u - 1.0;
        let b = 2.0 * v - 1.0;
        let offset = a * self.view.view_width / 2.0 * self.u + b * self.view.view_height / 2.0 * self.v;
        match self.projection {
            Projection::Perspective => {
                Ray::new(self.view.view_point, (self.view.proj_distance * self.dir + offset).normalize())
            }
            Projection::Parallel => Ray::new(self.view.view_point + offset, self.dir),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn perspective_centre_and_corner() {
        let c = Camera::new(Projection::Perspective, View::default());
        let centre = c.ray(0.5, 0.5);
        assert_eq!(centre.origin, Vec3::ZERO);
        assert_relative_eq!(centre.dir.z, -1.0);
        // Lower-left corner: a = b = −1 → (−0.5, −0.5, −1) normalized.
        let corner = c.ray(0.0, 0.0);
        let expected = Vec3::new(-0.5, -0.5, -1.0).normalize();
        assert_relative_eq!(corner.dir.x, expected.x, epsilon = 1e-6);
        assert_relative_eq!(corner.dir.y, expected.y, epsilon = 1e-6);
    }

    #[test]
    fn parallel_rays_share_a_direction() {
        let view = View {
            view_point: Vec3::new(0.0, 0.0, 5.0),
            view_width: 4.0,
            view_height: 2.0,
            ..View::default()
        };
        let c = Camera::new(Projection::Parallel, view);
        let r = c.ray(1.0, 0.0);
        assert_eq!(r.dir, -Vec3::Z);
        assert_relative_eq!(r.origin.x, 2.0);
        assert_relative_eq!(r.origin.y, -1.0);
    }
}
