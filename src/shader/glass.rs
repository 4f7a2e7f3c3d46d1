//! Glass: a smooth interface between air and a dielectric, no absorption, no tint.
//!
//! ```xml
//! <shader name="glass" type="Glass"><refractiveIndex>1.5</refractiveIndex></shader>
//! ```

use super::fresnel::fresnel;
use super::Continuation;
use crate::math::{reflect, Rgb, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct Glass {
    pub ior: f32,
    /// One of the two rays drawn, as the 2018 framework's GlassBSDF does: reflection with
    /// probability `R`, else refraction, weight 1 (the same mean as both weighted, with
    /// one ray a hit instead of a tree of them). The 2015 Glass shader traces both.
    pub drawn: bool,
}

impl Glass {
    /// The reflected and refracted rays (docs/scene-format.md §5). The normal points outside:
    /// from outside (`v·n > 0`) `N = n, n1 = 1, n2 = ior`, else `N = −n, n1 = ior, n2 = 1`.
    /// `R = fresnel(N, v, n2/n1)`, `refl = 2(v·N)N − v`; with `η = n1/n2` and
    /// `k = 1 − η²(1 − (v·N)²)`: `k < 0` is total internal reflection (only `refl`,
    /// weight 1), else `refr = −ηv + (η(v·N) − √k)N` with weight `1 − R`; when
    /// [`Glass::drawn`], `refl` alone where `u < R`, else `refr` alone, weight 1.
    pub fn continuations(&self, n: Vec3, v: Vec3, u: f32, out: &mut dyn FnMut(Continuation)) {
        let (nn, n1, n2) = if v.dot(n) > 0.0 { (n, 1.0, self.ior) } else { (-n, self.ior, 1.0) };
        let c1 = v.dot(nn);
        let refl = reflect(v, nn);
        let eta = n1 / n2;
        let k = 1.0 - eta * eta * (1.0 - c1 * c1);
        if k < 0.0 {
            out(Continuation::delta(refl, Rgb::WHITE));
            return;
        }
        let r = fresnel(nn, v, n2 / n1);
        let refr = -eta * v + (eta * c1 - k.sqrt()) * nn;
        match (self.drawn, u < r) {
            (false, _) => {
                out(Continuation::delta(refl, Rgb::splat(r)));
                out(Continuation::delta(refr, Rgb::splat(1.0 - r)));
            }
            (true, true) => out(Continuation::delta(refl, Rgb::WHITE)),
            (true, false) => out(Continuation::delta(refr, Rgb::WHITE)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn rays(g: &Glass, n: Vec3, v: Vec3) -> Vec<Continuation> {
        let mut out = Vec::new();
        g.continuations(n, v, 0.5, &mut |c| out.push(c));
        out
    }

    #[test]
    fn energy_is_conserved_and_snell_holds() {
        let g = Glass { ior: 1.5, drawn: false };
        for angle in [0.0f32, 0.3, 0.8, 1.2, 1.5] {
            let v = Vec3::new(angle.sin(), 0.0, angle.cos());
            let out = rays(&g, Vec3::Z, v);
            assert_eq!(out.len(), 2);
            assert_relative_eq!(out[0].weight.r + out[1].weight.r, 1.0, epsilon = 1e-6);
            // sin θt = sin θi / 1.5, on the other side.
            let t = out[1].dir;
            assert_relative_eq!(t.length(), 1.0, epsilon = 1e-5);
            assert_relative_eq!(-t.x, angle.sin() / 1.5, epsilon = 1e-5);
            assert!(t.z < 0.0);
        }
    }

    #[test]
    fn total_internal_reflection_from_inside() {
        let g = Glass { ior: 1.5, drawn: false };
        // Inside the glass (v on the −n side), 60° from the normal: beyond the 41.8° critical angle.
        let v = Vec3::new(0.866, 0.0, -0.5);
        let out = rays(&g, Vec3::Z, v);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].weight, Rgb::WHITE);
        // The mirror image stays inside: same side as v.
        assert_relative_eq!(out[0].dir.x, -0.866, epsilon = 1e-6);
        assert_relative_eq!(out[0].dir.z, -0.5, epsilon = 1e-6);
        // 20° from inside refracts out and conserves energy.
        let v = Vec3::new(0.342, 0.0, -0.940);
        let out = rays(&g, Vec3::Z, v);
        assert_eq!(out.len(), 2);
        assert_relative_eq!(out[0].weight.r + out[1].weight.r, 1.0, epsilon = 1e-6);
        assert!(out[1].dir.z > 0.0);
    }

    #[test]
    fn the_drawn_ray_is_one_of_the_two_with_weight_one() {
        let (both, drawn) = (Glass { ior: 1.5, drawn: false }, Glass { ior: 1.5, drawn: true });
        let v = Vec3::new(0.8, 0.0, 0.6);
        let pair = rays(&both, Vec3::Z, v);
        let r = pair[0].weight.r;
        let pick = |u: f32| {
            let mut out = Vec::new();
            drawn.continuations(Vec3::Z, v, u, &mut |c| out.push(c));
            assert_eq!((out.len(), out[0].weight), (1, Rgb::WHITE));
            out[0].dir
        };
        assert_eq!((pick(0.0), pick(r - 1e-6)), (pair[0].dir, pair[0].dir));
        assert_eq!((pick(r), pick(0.999)), (pair[1].dir, pair[1].dir));
    }
}
