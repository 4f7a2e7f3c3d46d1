//! Cameras: a ray for each point `(U, V)` of the image, `(0, 0)` at the lower left.
//!
//! ```xml
//! <camera type="PerspectiveCamera">
//!   <viewPoint>5 4 3</viewPoint><viewDir>-5 -4 -3</viewDir><viewUp>0 1 0</viewUp>
//!   <projDistance>5</projDistance><viewWidth>2.5</viewWidth><viewHeight>2.5</viewHeight>
//! </camera>
//! ```
//! `ParallelCamera` (Ray 1: `OrthographicCamera`) takes the same fields but
//! `projDistance`, plus `projNormal` for an oblique projection (docs/scene-format.md §3).
//!
//! Depth of field (ray2's extension, perspective only): a thin lens of diameter
//! `<aperture>` at `viewPoint`, focused on the plane `<focusDistance>` ahead along
//! `viewDir` (default: `projDistance`). Without `aperture` (or with 0) the camera is the
//! format's pinhole.

use crate::math::{Vec2, Vec3};
use crate::ray::Ray;
use crate::sampler::concentric_disk;

/// The fields common to both cameras, as written in the scene (defaults: docs/scene-format.md §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub view_point: Vec3,
    pub view_dir: Vec3,
    pub view_up: Vec3,
    pub proj_normal: Vec3,
    pub view_width: f32,
    pub view_height: f32,
    pub proj_distance: f32,
    /// Lens diameter (0: a pinhole).
    pub aperture: f32,
    /// Distance of the plane in focus along `viewDir`; `None`: `proj_distance`.
    pub focus_distance: Option<f32>,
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
            aperture: 0.0,
            focus_distance: None,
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
    /// `v = normalize(w × u)`. Each normalization is checked (`try_normalize`: a vector
    /// too short, too long or parallel to the other gives none), and the error names the
    /// field at fault.
    pub fn new(projection: Projection, view: View) -> Result<Camera, &'static str> {
        let dir =
            view.view_dir.try_normalize().ok_or("the camera's viewDir is zero or too short to normalize")?;
        let w = match projection {
            Projection::Perspective => -dir,
            Projection::Parallel => {
                let pn = if view.proj_normal == Vec3::ZERO { view.view_dir } else { view.proj_normal };
                let pn = pn.try_normalize().ok_or("the camera's projNormal is too short to normalize")?;
                if pn.dot(dir) > 0.0 {
                    -pn
                } else {
                    pn
                }
            }
        };
        let u = view.view_up.cross(w).try_normalize().ok_or(match projection {
            Projection::Perspective => "the camera's viewUp is zero or parallel to viewDir",
            Projection::Parallel => "the camera's viewUp is zero or parallel to its projNormal (or viewDir)",
        })?;
        let v = w.cross(u).normalize();
        Ok(Camera { projection, view, u, v, dir })
    }

    /// The ray through image point `(U, V) ∈ [0, 1]²`; `a = 2U − 1`, `b = 2V − 1`.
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

    /// Whether rays depend on a lens sample (a perspective camera with an aperture).
    pub fn has_lens(&self) -> bool {
        self.view.aperture > 0.0 && self.projection == Projection::Perspective
    }

    /// The thin-lens ray through image point `(U, V)` for lens sample `lens ∈ [0, 1)²`:
    /// the pinhole ray `d` meets the focal plane at `f = o + d·F/(d·viewDir)`; the ray
    /// leaves `o' = o + (A/2)(x·u + y·v)`, `(x, y)` the lens sample mapped to the unit
    /// disk, towards `f`. Every ray of a pixel meets at `f`, so the focal plane is sharp;
    /// a point at depth `z` blurs into a disk of diameter `A·|1/F − 1/z|·d` on the image
    /// plane (at distance `d` = projDistance).
    pub fn ray_through_lens(&self, u: f32, v: f32, lens: Vec2) -> Ray {
        let pinhole = self.ray(u, v);
        if !self.has_lens() {
            return pinhole;
        }
        let focus = self.view.focus_distance.unwrap_or(self.view.proj_distance);
        let target = pinhole.at(focus / pinhole.dir.dot(self.dir));
        let disk = concentric_disk(lens) * (self.view.aperture / 2.0);
        let origin = pinhole.origin + disk.x * self.u + disk.y * self.v;
        Ray::new(origin, (target - origin).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn perspective_centre_and_corner() {
        let c = Camera::new(Projection::Perspective, View::default()).unwrap();
        let centre = c.ray(0.5, 0.5);
        assert_eq!(centre.origin, Vec3::ZERO);
        assert_relative_eq!(centre.dir.z, -1.0);
        // Lower-left corner: a = b = −1 → (−0.5, −0.5, −1) normalized.
        let corner = c.ray(0.0, 0.0);
        let expected = Vec3::new(-0.5, -0.5, -1.0).normalize();
        assert_relative_eq!(corner.dir.x, expected.x, epsilon = 1e-6);
        assert_relative_eq!(corner.dir.y, expected.y, epsilon = 1e-6);
    }

    fn lens_camera(aperture: f32, focus: f32) -> Camera {
        let view = View { aperture, focus_distance: Some(focus), proj_distance: 2.0, ..View::default() };
        Camera::new(Projection::Perspective, view).unwrap()
    }

    /// Where `ray` crosses the plane `z = −depth`.
    fn at_depth(ray: &Ray, depth: f32) -> Vec3 {
        ray.at((-depth - ray.origin.z) / ray.dir.z)
    }

    #[test]
    fn the_focal_plane_is_sharp() {
        let c = lens_camera(0.5, 4.0);
        let pinhole = c.ray(0.3, 0.7);
        let focus = at_depth(&pinhole, 4.0);
        for lens in [Vec2::new(0.0, 0.0), Vec2::new(0.99, 0.5), Vec2::new(0.2, 0.9), Vec2::splat(0.5)] {
            let r = c.ray_through_lens(0.3, 0.7, lens);
            assert!((at_depth(&r, 4.0) - focus).length() < 1e-5, "lens {lens}");
        }
        // The lens spreads the origins over its disk.
        let rim = c.ray_through_lens(0.3, 0.7, Vec2::new(1.0, 0.5));
        assert_relative_eq!(rim.origin.length(), 0.25, epsilon = 1e-6);
    }

    #[test]
    fn off_focus_points_blur_into_the_circle_of_confusion() {
        // A point on the axis at depth z, seen through the rim of the lens, appears on the
        // image plane (z = −d) at radius (A/2)·d·|1/F − 1/z|: find the image point whose
        // rim ray passes through it, and compare.
        let (aperture, focus, d) = (0.5, 4.0, 2.0);
        let c = lens_camera(aperture, focus);
        for z in [2.0f32, 3.0, 8.0] {
            let expected = aperture / 2.0 * d * (1.0 / focus - 1.0 / z).abs();
            // The rim point (A/2, 0) of the lens is lens sample (1, 0.5); the rim ray must
            // cross the axis at depth z. Bisect over U along the image's horizontal axis.
            let miss = |u: f32| at_depth(&c.ray_through_lens(u, 0.5, Vec2::new(1.0, 0.5)), z).x;
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if (miss(mid) > 0.0) == (miss(hi) > 0.0) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            // Image-plane radius: |a|·W/2 with a = 2U − 1 and W = 1.
            let radius = (2.0 * lo - 1.0).abs() * 0.5;
            assert_relative_eq!(radius, expected, max_relative = 1e-3);
        }
    }

    #[test]
    fn parallel_rays_share_a_direction() {
        let view = View {
            view_point: Vec3::new(0.0, 0.0, 5.0),
            view_width: 4.0,
            view_height: 2.0,
            ..View::default()
        };
        let c = Camera::new(Projection::Parallel, view).unwrap();
        let r = c.ray(1.0, 0.0);
        assert_eq!(r.dir, -Vec3::Z);
        assert_relative_eq!(r.origin.x, 2.0);
        assert_relative_eq!(r.origin.y, -1.0);
    }

    #[test]
    fn degenerate_bases_are_refused_for_both_projections() {
        let tiny = Vec3::new(1e-30, 0.0, 0.0);
        let huge = Vec3::new(3e38, 3e38, 0.0); // its squared length overflows
        for projection in [Projection::Perspective, Projection::Parallel] {
            for view_dir in [Vec3::ZERO, tiny, huge] {
                let e = Camera::new(projection, View { view_dir, ..View::default() }).unwrap_err();
                assert!(e.contains("viewDir"), "{e}");
            }
            let e = Camera::new(projection, View { view_up: -Vec3::Z, ..View::default() }).unwrap_err();
            assert!(e.contains("viewUp"), "{e}");
        }
        // A ParallelCamera whose projNormal is parallel to viewUp gave a NaN basis.
        let oblique = View { proj_normal: Vec3::new(0.0, 2.0, 0.0), ..View::default() };
        let e = Camera::new(Projection::Parallel, oblique).unwrap_err();
        assert!(e.contains("projNormal"), "{e}");
        let e = Camera::new(Projection::Parallel, View { proj_normal: tiny, ..View::default() }).unwrap_err();
        assert!(e.contains("projNormal"), "{e}");
    }
}
