//! The watertight ray–triangle test (Woop, Benthin & Wald, JCGT 2013), four triangles at
//! a time.
//!
//! The ray is turned into a shear transform that maps its direction onto +z; the three
//! edge functions of the sheared triangle decide inside/outside, computed again in `f64`
//! when one of them is exactly zero. A ray through a shared edge or vertex therefore hits
//! at least one of the triangles that meet there: no cracks, which the plain
//! Möller–Trumbore test does not promise.
//!
//! Once inside, `t` comes from the plane equation `t = n·(p0 − o) / n·d` with
//! `n = (p1 − p0) × (p2 − p0)` rather than from the sheared edge functions: for a large
//! triangle seen from close by (a shadow ray leaving a floor), the edge-function `t` sums
//! large terms that cancel and can be off by more than the ray's distance to the plane,
//! which creates false self-hits; the plane form has no such cancellation.
//!
//! The test runs on four triangles in structure-of-arrays form ([`Triangles4`], one SSE
//! lane each, the BVH's leaf layout); a single triangle is one lane of it, so every
//! accelerator computes bit-identical answers.

use crate::math::{Vec3, Vec4};
use crate::ray::Ray;

/// Four triangles: `p[c][k]` holds coordinate `k` of corner `c`, one triangle per lane.
/// A lane whose coordinates are NaN never hits.
pub type Triangles4 = [[Vec4; 3]; 3];

/// The per-ray constants of the test: the dominant axis `kz` of the direction, the two
/// others `kx`, `ky` (swapped to keep the winding), and the shear `(Sₓ, S_y)`.
#[derive(Clone, Copy, Debug)]
pub struct TriangleRay {
    origin: Vec3,
    dir: Vec3,
    /// `[kx, ky, kz]`.
    axes: [usize; 3],
    /// `Sₓ = −d[kx]/d[kz]`, `S_y = −d[ky]/d[kz]`.
    shear: [f32; 2],
    t_min: f32,
    t_max: f32,
}

/// What [`TriangleRay::intersect4`] found: the lanes hit within `[t_min, t_max]` (a bit
/// mask), and per lane `t`, the edge functions `v`, `w`, their sum `det` and the normal.
#[derive(Clone, Copy, Debug)]
pub struct Hits4 {
    pub mask: u32,
    pub t: Vec4,
    v: Vec4,
    w: Vec4,
    det: Vec4,
    n: [Vec4; 3],
}

impl Hits4 {
    /// Lane `l`'s barycentrics `[u, v]` (Embree's convention: the hit is at
    /// `(1 − u − v)·p0 + u·p1 + v·p2`) and unnormalized normal `(p1 − p0) × (p2 − p0)`.
    pub fn lane(&self, l: usize) -> (f32, [f32; 2], Vec3) {
        let inv = 1.0 / self.det[l];
        (self.t[l], [self.v[l] * inv, self.w[l] * inv], Vec3::new(self.n[0][l], self.n[1][l], self.n[2][l]))
    }

    /// The hit lane with the smallest `t` (the first of equals), if any.
    pub fn nearest(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        let mut mask = self.mask;
        while mask != 0 {
            let l = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if best.is_none_or(|b| self.t[l] < self.t[b]) {
                best = Some(l);
            }
        }
        best
    }
}

impl TriangleRay {
    pub fn new(ray: &Ray) -> TriangleRay {
        let d = ray.dir;
        let a = d.abs();
        let kz = if a.x > a.y && a.x > a.z {
            0
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        TriangleRay {
            origin: ray.origin,
            dir: d,
            axes: [kx, ky, kz],
            shear: [-(d[kx] / d[kz]), -(d[ky] / d[kz])],
            t_min: ray.t_min,
            t_max: ray.t_max,
        }
    }

    /// Narrows the accepted interval's far end (after a closer hit).
    pub fn set_t_max(&mut self, t: f32) {
        self.t_max = t;
    }

    /// Intersects four triangles at once.
    ///
    /// With `A, B, C` the corners relative to the origin, sheared:
    /// `Aₓ = A[kx] + Sₓ·A[kz]`, `A_y = A[ky] + S_y·A[kz]`; the edge functions are
    /// `U = CₓB_y − C_yBₓ`, `V = AₓC_y − A_yCₓ`, `W = BₓA_y − B_yAₓ`; a lane misses
    /// unless all three share a sign; `det = U + V + W`, `u = V/det`, `v = W/det`, and
    /// `t` from the plane (see the module docs).
    #[inline(always)]
    pub fn intersect4(&self, p: &Triangles4) -> Hits4 {
        let o = self.origin.to_array();
        let rel = |c: usize| -> [Vec4; 3] { [0, 1, 2].map(|k| p[c][k] - Vec4::splat(o[k])) };
        let [kx, ky, kz] = self.axes;
        let [sx, sy] = self.shear.map(Vec4::splat);
        let sheared = |r: &[Vec4; 3]| (r[kx] + sx * r[kz], r[ky] + sy * r[kz]);
        let (a, b, c) = (rel(0), rel(1), rel(2));
        let ((ax, ay), (bx, by), (cx, cy)) = (sheared(&a), sheared(&b), sheared(&c));
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        let zero = u.cmpeq(Vec4::ZERO) | v.cmpeq(Vec4::ZERO) | w.cmpeq(Vec4::ZERO);
        let mut redo = zero.bitmask();
        while redo != 0 {
            let l = redo.trailing_zeros() as usize;
            redo &= redo - 1;
            let f = |x: Vec4| f64::from(x[l]);
            u[l] = (f(cx) * f(by) - f(cy) * f(bx)) as f32;
            v[l] = (f(ax) * f(cy) - f(ay) * f(cx)) as f32;
            w[l] = (f(bx) * f(ay) - f(by) * f(ax)) as f32;
        }
        let negative = u.cmplt(Vec4::ZERO) | v.cmplt(Vec4::ZERO) | w.cmplt(Vec4::ZERO);
        let positive = u.cmpgt(Vec4::ZERO) | v.cmpgt(Vec4::ZERO) | w.cmpgt(Vec4::ZERO);
        let det = u + v + w;
        let e1 = [0, 1, 2].map(|k| p[1][k] - p[0][k]);
        let e2 = [0, 1, 2].map(|k| p[2][k] - p[0][k]);
        let n = [e1[1] * e2[2] - e2[1] * e1[2], e1[2] * e2[0] - e2[2] * e1[0], e1[0] * e2[1] - e2[0] * e1[1]];
        let d = self.dir.to_array().map(Vec4::splat);
        let t = (n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
        // NaN (padding lanes, degenerate input) fails every comparison below but `!=`,
        // and `det.abs() < ∞` rejects it.
        let valid = !(negative & positive)
            & det.cmpne(Vec4::ZERO)
            & det.abs().cmplt(Vec4::INFINITY)
            & t.cmpge(Vec4::splat(self.t_min))
            & t.cmple(Vec4::splat(self.t_max));
        Hits4 { mask: valid.bitmask(), t, v, w, det, n }
    }

    /// Intersects triangle `(p0, p1, p2)`: returns `(t, [u, v], n)` with the hit at
    /// `(1 − u − v)·p0 + u·p1 + v·p2` (Embree's convention), `t ∈ [t_min, t_max]`, and the
    /// unnormalized normal `n = (p1 − p0) × (p2 − p0)`. One lane of [`Self::intersect4`].
    pub fn intersect(&self, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<(f32, [f32; 2], Vec3)> {
        let lane = |v: f32| Vec4::new(v, f32::NAN, f32::NAN, f32::NAN);
        let p = [p0, p1, p2].map(|c| c.to_array().map(lane));
        let hits = self.intersect4(&p);
        (hits.mask & 1 != 0).then(|| hits.lane(0))
    }
}

/// Intersects `ray` with triangle `(p0, p1, p2)`; see [`TriangleRay::intersect`].
pub fn intersect_triangle(ray: &Ray, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<(f32, [f32; 2], Vec3)> {
    TriangleRay::new(ray).intersect(p0, p1, p2)
}
#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn tri() -> (Vec3, Vec3, Vec3) {
        (Vec3::ZERO, Vec3::X, Vec3::Y)
    }

    #[test]
    fn hits_inside_with_barycentrics() {
        let (a, b, c) = tri();
        for dir in [-Vec3::Z, Vec3::new(0.1, -0.2, -1.0)] {
            let target = Vec3::new(0.25, 0.5, 0.0);
            let ray = Ray::new(target - 2.0 * dir, dir);
            let (t, [u, v], n) = intersect_triangle(&ray, a, b, c).unwrap();
            assert_relative_eq!(t, 2.0, epsilon = 1e-6);
            assert_relative_eq!(u, 0.25, epsilon = 1e-6);
            assert_relative_eq!(v, 0.5, epsilon = 1e-6);
            assert_eq!(n, Vec3::Z);
        }
        // Both windings hit (no back-face culling).
        let ray = Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::Z);
        assert!(intersect_triangle(&ray, a, b, c).is_some());
    }

    #[test]
    fn each_lane_answers_as_its_triangle_alone() {
        let tris = [
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            [Vec3::new(0.0, 0.0, -1.0), Vec3::new(2.0, 0.0, -1.0), Vec3::new(0.0, 2.0, -1.0)],
            [Vec3::new(5.0, 5.0, 0.0), Vec3::new(6.0, 5.0, 0.0), Vec3::new(5.0, 6.0, 0.0)],
            [Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.0, 1.0, -0.5), Vec3::new(1.0, 0.0, -0.5)],
        ];
        let p: Triangles4 =
            std::array::from_fn(|c| std::array::from_fn(|k| Vec4::from_array(tris.map(|t| t[c][k]))));
        let ray = Ray::new(Vec3::new(0.2, 0.3, 2.0), Vec3::new(0.01, -0.02, -1.0));
        let tr = TriangleRay::new(&ray);
        let hits = tr.intersect4(&p);
        for (l, [a, b, c]) in tris.iter().enumerate() {
            let alone = tr.intersect(*a, *b, *c);
            assert_eq!(hits.mask & 1 << l != 0, alone.is_some(), "lane {l}");
            if let Some(found) = alone {
                assert_eq!(hits.lane(l), found);
            }
        }
        assert_eq!(hits.mask, 0b1011);
        assert_eq!(hits.nearest(), Some(0));
    }

    #[test]
    fn misses_outside_and_behind_and_beyond() {
        let (a, b, c) = tri();
        assert!(intersect_triangle(&Ray::new(Vec3::new(0.8, 0.8, 1.0), -Vec3::Z), a, b, c).is_none());
        assert!(intersect_triangle(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::Z), a, b, c).is_none());
        let mut short = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
        short.t_max = 0.5;
        assert!(intersect_triangle(&short, a, b, c).is_none());
    }

    #[test]
    fn parallel_ray_and_degenerate_triangle_miss() {
        let (a, b, c) = tri();
        assert!(intersect_triangle(&Ray::new(Vec3::new(0.2, 0.2, 0.0), Vec3::X), a, b, c).is_none());
        let ray = Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z);
        assert!(intersect_triangle(&ray, a, b, Vec3::new(2.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn shared_edges_and_vertices_are_watertight() {
        // A fan of triangles around the origin; rays through the shared edges and the
        // shared vertex must hit at least one of them.
        let ring: Vec<Vec3> = (0..7)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 7.0;
                Vec3::new(a.cos() * 1.3, a.sin() * 0.7, 0.1 * a.sin())
            })
            .collect();
        let hits = |ray: &Ray| {
            (0..7)
                .filter(|&k| intersect_triangle(ray, Vec3::ZERO, ring[k], ring[(k + 1) % 7]).is_some())
                .count()
        };
        for (k, corner) in ring.iter().enumerate() {
            for s in [0.1f32, 0.37, 0.5, 0.93] {
                let p = *corner * s;
                for dir in [-Vec3::Z, Vec3::new(0.3, 0.1, -1.0), Vec3::new(-0.7, 0.2, -0.3)] {
                    let ray = Ray::new(p - 3.0 * dir, dir);
                    assert!(hits(&ray) >= 1, "edge {k} at {s} along {dir}");
                }
            }
        }
        let through_vertex = Ray::new(Vec3::new(0.0, 0.0, 3.0), -Vec3::Z);
        assert!(hits(&through_vertex) >= 1);
    }

    #[test]
    fn large_triangle_seen_from_just_above_gives_no_false_hit() {
        // A ray leaving 2.4e-5 above the plane z = 0.95 of a 12-unit triangle, moving away
        // (found by crossval on the glass-ball scene): the hit would be behind the origin.
        let (a, b, c) =
            (Vec3::new(-6.0, -1.0, 0.95), Vec3::new(6.0, -0.99, 0.95), Vec3::new(6.0, -1.0, 0.95));
        let ray = Ray {
            t_max: 7.85,
            ..Ray::new(
                Vec3::new(1.4139247, -0.997343, 0.9500242),
                Vec3::new(-0.68928427, 0.50892943, 0.5156336),
            )
        };
        assert!(intersect_triangle(&ray, a, b, c).is_none());
        let back = Ray::new(ray.origin, -ray.dir);
        let (t, _, _) = intersect_triangle(&back, a, b, c).unwrap();
        assert_relative_eq!(t, 0.0000242 / 0.5156336, epsilon = 1e-9);
    }
}
