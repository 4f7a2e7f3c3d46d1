//! The BSDFs of the course's 2018 framework (`<bsdf type="…">`, docs/scene-format.md §11):
//! physically based reflectance `f(l, v)` per steradian, which an integrator weighs by
//! `n·l` and the light's irradiance.
//!
//! - `LambertianBSDF`: `f = kd/π` where `n·l ≥ 0` and `n·v ≥ 0`, else 0.
//! - `MicrofacetBSDF`: `f = kd/π + ks·F·D·G/(4|n·l||n·v|)` where `n·l > 0` and `n·v > 0`,
//!   with `h = normalize(l + v)`, `F` the exact dielectric Fresnel factor of `|l·h|` for
//!   relative index `η` (air outside; [`fresnel_of_cos`]), `D` Beckmann
//!   `exp(−tan²θh/α²)/(π α² cos⁴θh)` or GGX `α²/(π cos⁴θh (α² + tan²θh)²)`, and
//!   `G = G₁(l)·G₁(v)` separable Smith: for Beckmann Walter et al. 2007's rational fit in
//!   `a = 1/(α tan θ)`, for GGX `2/(1 + √(1 + α² tan²θ))`; each `G₁` is 0 where the
//!   direction's side of `h` and of `n` differ.

use super::fresnel_of_cos;
use crate::math::{Rgb, Vec3};
use std::f32::consts::PI;

/// A microfacet normal distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    Beckmann,
    Ggx,
}

/// A microfacet lobe: its distribution, roughness `α` and the relative refractive index
/// `η` of its Fresnel factor. Made by [`Microfacet::new`], which keeps `α` where f32
/// evaluates the lobe finitely.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    pub distribution: Distribution,
    pub alpha: f32,
    pub eta: f32,
}

/// The least roughness a lobe is evaluated with: the smooth limit. Below it `α²` heads for
/// f32's underflow (at `α = 10⁻³⁰` it is 0, and `D`'s `exp(−tan²θ/α²)/(πα²)` is 0/0) and the
/// peak `D = 1/(πα²)` squared by the MIS weights overflows; at 10⁻⁶ the lobe is already a
/// mirror on screen (its BSDF-sampled directions are the mirror direction to f32's
/// precision) with every term finite. The 2015 shaders' floor is the same
/// ([`crate::scene::MIN_ROUGHNESS`]).
pub const MIN_ALPHA: f32 = 1e-6;

/// The largest roughness a lobe is evaluated with: the flat limit. Past it `α²` and then
/// `(α² + tan²θ)²` overflow (GGX's `D` is ∞/∞ at `α = 10³⁰`), while already at 10⁴ the lobe
/// reflects less than 10⁻¹⁰ of uniform light to any view more than a degree above the
/// horizon (`G₁ ≈ 2/(α tan θ)`; GGX's microfacets of such roughness gather at grazing
/// angles): a rougher lobe reflects that nothing too.
pub const MAX_ALPHA: f32 = 1e4;

/// A `<bsdf>` with a lobe to evaluate (a GlassBSDF, all mirror and refraction, is the
/// shader model `Glass`).
#[derive(Clone, Debug, PartialEq)]
pub enum Bsdf {
    Lambertian {
        diffuse: Rgb,
    },
    Microfacet {
        diffuse: Rgb,
        specular: Rgb,
        lobe: Microfacet,
    },
    /// A mirror coat of index `ior` over `substrate`: direct light sees the substrate
    /// alone (no `1 − R`), and the coat reflects `R = fresnel(n, v, ior)` of what the
    /// mirror direction brings (the framework draws that mirror with probability `R` and
    /// weight 1; ray2 traces it with weight `R`, the same mean). Its [`Bsdf::sample`] and
    /// [`Bsdf::pdf`] are the substrate's: with `eval` they make every estimator's image
    /// the light-sampling one. (The framework's own `sample` divides by the view cosine
    /// where the drawn direction's belongs, and its `pdf` is 0; its integrators that would
    /// use them are stubs, and no staff scene does.)
    Glazed {
        ior: f32,
        substrate: Box<Bsdf>,
    },
}

impl Bsdf {
    /// `f(l, v)` at a point with unit normal `n`, for unit `l` (towards the light) and `v`
    /// (towards the viewer); `diffuse` replaces the BSDF's own diffuse colour (a texture).
    pub fn eval(&self, diffuse: Rgb, n: Vec3, l: Vec3, v: Vec3) -> Rgb {
        let (nl, nv) = (n.dot(l), n.dot(v));
        match self {
            Bsdf::Lambertian { .. } if nl >= 0.0 && nv >= 0.0 => diffuse * (1.0 / PI),
            Bsdf::Microfacet { specular, lobe, .. } if nl > 0.0 && nv > 0.0 => {
                diffuse * (1.0 / PI) + *specular * lobe.eval(n, l, v)
            }
            Bsdf::Glazed { substrate, .. } => substrate.eval(diffuse, n, l, v),
            _ => Rgb::BLACK,
        }
    }

    /// The diffuse colour a texture would replace.
    pub fn diffuse(&self) -> Rgb {
        match self {
            Bsdf::Lambertian { diffuse } | Bsdf::Microfacet { diffuse, .. } => *diffuse,
            Bsdf::Glazed { substrate, .. } => substrate.diffuse(),
        }
    }

    /// A direction drawn from the BSDF for viewer direction `v` with `u ∈ [0, 1)²`, its
    /// `f(ω, v)` and its density `p(ω)` per steradian, as the framework samples: a
    /// LambertianBSDF cosine-weighted (`p = n·ω/π`); a MicrofacetBSDF, diffuse part
    /// included, by a half vector `h` drawn from `D(h)·(n·h)` and `ω` its mirror of `v`
    /// (`p = D·(n·h)/(4|v·h|)`); a GlazedBSDF as its substrate; `None` where the draw
    /// gives no usable direction.
    pub fn sample(&self, diffuse: Rgb, n: Vec3, v: Vec3, u: crate::math::Vec2) -> Option<(Vec3, Rgb, f32)> {
        let (t, b) = tangents(n);
        let phi = 2.0 * PI * u.y;
        let local =
            |sin: f32, cos: f32| (t * (sin * phi.cos()) + b * (sin * phi.sin()) + n * cos).normalize();
        let dir = match self {
            Bsdf::Lambertian { .. } => local(u.x.sqrt(), (1.0 - u.x).max(0.0).sqrt()),
            Bsdf::Microfacet { lobe, .. } => {
                let a2 = lobe.alpha * lobe.alpha;
                let tan2 = match lobe.distribution {
                    Distribution::Beckmann => -a2 * (1.0 - u.x).ln(),
                    Distribution::Ggx => a2 * u.x / (1.0 - u.x),
                };
                let cos2 = 1.0 / (1.0 + tan2);
                let h = local((1.0 - cos2).max(0.0).sqrt(), cos2.sqrt());
                (h * (2.0 * v.dot(h)) - v).normalize()
            }
            Bsdf::Glazed { substrate, .. } => return substrate.sample(diffuse, n, v, u),
        };
        let pdf = self.pdf(n, dir, v);
        (pdf > 0.0 && pdf.is_finite()).then(|| (dir, self.eval(diffuse, n, dir, v), pdf))
    }

    /// The density [`Bsdf::sample`] draws `l` with for viewer direction `v`.
    pub fn pdf(&self, n: Vec3, l: Vec3, v: Vec3) -> f32 {
        let (nl, nv) = (n.dot(l), n.dot(v));
        match self {
            Bsdf::Lambertian { .. } => nl.max(0.0) / PI,
            Bsdf::Microfacet { lobe, .. } if nl > 0.0 && nv > 0.0 => {
                let h = (l + v).normalize();
                let (vh, lh) = (v.dot(h), l.dot(h));
                if lh == 0.0 || vh / nv <= 0.0 || lh / nl <= 0.0 {
                    return 0.0;
                }
                lobe.d(h.dot(n)) * h.dot(n).abs() / (4.0 * lh.abs())
            }
            Bsdf::Glazed { substrate, .. } => substrate.pdf(n, l, v),
            _ => 0.0,
        }
    }
}

/// Two unit tangents completing unit `n` to an orthonormal frame: `t = normalize(e × n)`,
/// `b = n × t`, with `e` the axis after the one of `n`'s largest component. The frame turns
/// continuously with `n` except where two components tie for largest, never near an axis:
/// glam's `any_orthonormal_pair` switches where `n.z` changes sign, so a wall's normal whose
/// `z` is ± a rounding error got either of two frames, and one path traced through two
/// accelerators drew different directions from the same random numbers.
fn tangents(n: Vec3) -> (Vec3, Vec3) {
    let a = n.abs();
    let e = if a.x >= a.y && a.x >= a.z {
        Vec3::Y
    } else if a.y >= a.z {
        Vec3::Z
    } else {
        Vec3::X
    };
    let t = e.cross(n).normalize();
    (t, n.cross(t))
}

impl Microfacet {
    /// The lobe of `distribution` with roughness `alpha` (positive; kept within
    /// [`MIN_ALPHA`]..=[`MAX_ALPHA`], the limits every rougher or smoother lobe renders as)
    /// and relative index `eta`.
    pub fn new(distribution: Distribution, alpha: f32, eta: f32) -> Microfacet {
        Microfacet { distribution, alpha: alpha.clamp(MIN_ALPHA, MAX_ALPHA), eta }
    }

    /// `F·D·G/(4|n·l||n·v|)` for `n·l > 0`, `n·v > 0` (see the module docs).
    pub fn eval(&self, n: Vec3, l: Vec3, v: Vec3) -> f32 {
        let h = (l + v).normalize();
        let g = self.g1(l, h, n) * self.g1(v, h, n);
        fresnel_of_cos(l.dot(h).abs(), self.eta) * self.d(h.dot(n)) * g
            / (4.0 * n.dot(l).abs() * n.dot(v).abs())
    }

    /// The distribution `D` at `cos θh = c`.
    fn d(&self, c: f32) -> f32 {
        if c <= 0.0 {
            return 0.0;
        }
        let (c2, a2) = (c * c, self.alpha * self.alpha);
        let tan2 = (1.0 - c2) / c2;
        match self.distribution {
            Distribution::Beckmann => (-tan2 / a2).exp() / (PI * a2 * c2 * c2),
            Distribution::Ggx => a2 / PI / (c2 * c2) / ((a2 + tan2) * (a2 + tan2)),
        }
    }

    /// Smith's one-direction masking `G₁` of unit `w` for microfacet normal `h`.
    fn g1(&self, w: Vec3, h: Vec3, n: Vec3) -> f32 {
        let wn = w.dot(n);
        match w.dot(h) / wn {
            side if side > 0.0 => {}
            _ => return 0.0, // the other side of h than of n, or undefined
        }
        let cos = wn.abs();
        let tan = (1.0 - cos * cos).max(0.0).sqrt() / cos;
        match self.distribution {
            Distribution::Beckmann => {
                let a = 1.0 / (self.alpha * tan);
                if a >= 1.6 {
                    1.0
                } else {
                    (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
                }
            }
            Distribution::Ggx => 2.0 / (1.0 + (1.0 + self.alpha * self.alpha * tan * tan).sqrt()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn fresnel_matches_known_values() {
        // Normal incidence: ((η − 1)/(η + 1))², 0.04 for glass.
        assert_relative_eq!(fresnel_of_cos(1.0, 1.5), 0.04, epsilon = 1e-6);
        assert_relative_eq!(fresnel_of_cos(0.0, 1.5), 1.0, epsilon = 1e-6);
    }

    /// Every roughness, from below f32's underflow to past its overflow, evaluates, samples
    /// and weighs finitely: what lies beyond [`MIN_ALPHA`] and [`MAX_ALPHA`] renders as those
    /// limits, and the flat one reflects (almost) nothing.
    #[test]
    fn extreme_roughness_is_finite_in_eval_sample_and_pdf() {
        let n = Vec3::Z;
        let dirs: Vec<Vec3> = (0..24)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .map(|(i, j)| {
                let cos = 1.0 - (i as f32 + 0.5) / 24.0;
                let phi = 2.0 * PI * j as f32 / 12.0;
                let sin = (1.0 - cos * cos).sqrt();
                Vec3::new(sin * phi.cos(), sin * phi.sin(), cos)
            })
            .chain([Vec3::Z, Vec3::new(1.0, 0.0, 1e-7).normalize()])
            .collect();
        for distribution in [Distribution::Beckmann, Distribution::Ggx] {
            for alpha in [1e-38, 1e-30, 1e-20, 1e-10, MIN_ALPHA, 1e-3, 0.5, 100.0, MAX_ALPHA, 1e30, f32::MAX]
            {
                let lobe = Microfacet::new(distribution, alpha, 1.5);
                let bsdf = Bsdf::Microfacet { diffuse: Rgb::BLACK, specular: Rgb::WHITE, lobe };
                let what = format!("{distribution:?} α {alpha:e}");
                for &v in &dirs {
                    for &l in &dirs {
                        let (f, pdf) = (bsdf.eval(Rgb::BLACK, n, l, v).r, bsdf.pdf(n, l, v));
                        assert!(f.is_finite() && f >= 0.0, "{what}: f {f} at {l} {v}");
                        // Squared by the MIS weights.
                        assert!((pdf * pdf).is_finite() && pdf >= 0.0, "{what}: pdf {pdf} at {l} {v}");
                    }
                    for k in 0..64 {
                        let u = crate::math::Vec2::new((k % 8) as f32 / 8.0, (k / 8) as f32 / 8.0);
                        if let Some((l, f, pdf)) = bsdf.sample(Rgb::BLACK, n, v, u) {
                            let ok = l.is_finite() && f.r.is_finite() && (pdf * pdf).is_finite();
                            assert!(ok, "{what}: drew {l} f {f:?} pdf {pdf} for {v}");
                        }
                    }
                }
            }
            // The flat limit reflects nothing worth a pixel, seen from anywhere more than a
            // degree above the horizon (the grid's lowest view is 1.2° above it).
            let flat = Microfacet::new(distribution, MAX_ALPHA, 1.5);
            for &v in &dirs[..dirs.len() - 1] {
                let r: f32 =
                    dirs.iter().map(|&l| if l.z > 0.0 && v.z > 0.0 { flat.eval(n, l, v) } else { 0.0 }).sum();
                assert!(r * 2.0 * PI / dirs.len() as f32 <= 1e-10, "{distribution:?}: {r} at {v}");
            }
        }
    }

    /// A Lambertian BSDF of albedo ρ reflects ρ of uniform incident light, and a
    /// microfacet lobe at most what arrives (its integral of `f·cos` over the hemisphere,
    /// estimated on a fine grid, stays ≤ 1 and near the Fresnel-weighted albedo).
    #[test]
    fn reflectances_integrate_to_at_most_one() {
        let n = Vec3::Z;
        let integral = |bsdf: &Bsdf, v: Vec3| {
            let (steps, mut sum) = (400, Rgb::BLACK);
            for i in 0..steps {
                for j in 0..steps {
                    // Uniform in cos θ and φ: dω = d(cos θ) dφ.
                    let cos = (i as f32 + 0.5) / steps as f32;
                    let phi = 2.0 * PI * (j as f32 + 0.5) / steps as f32;
                    let sin = (1.0 - cos * cos).sqrt();
                    let l = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
                    sum += bsdf.eval(bsdf.diffuse(), n, l, v) * cos;
                }
            }
            sum * (2.0 * PI / (steps * steps) as f32)
        };
        // The same integral estimated by sampling the BSDF (mean of f·cos/p over a grid of
        // u): `sample` and `pdf` agree with `eval` only if this matches.
        let sampled = |bsdf: &Bsdf, v: Vec3| {
            let (steps, mut sum) = (300, 0.0f64);
            for i in 0..steps {
                for j in 0..steps {
                    let u = crate::math::Vec2::new(
                        (i as f32 + 0.5) / steps as f32,
                        (j as f32 + 0.5) / steps as f32,
                    );
                    if let Some((l, f, pdf)) = bsdf.sample(bsdf.diffuse(), n, v, u) {
                        assert_relative_eq!(pdf, bsdf.pdf(n, l, v), max_relative = 1e-3);
                        sum += (f.r * n.dot(l).abs() / pdf) as f64;
                    }
                }
            }
            sum / (steps * steps) as f64
        };
        let white = Bsdf::Lambertian { diffuse: Rgb::splat(0.5) };
        assert_relative_eq!(integral(&white, Vec3::Z).r, 0.5, epsilon = 1e-3);
        assert_relative_eq!(sampled(&white, Vec3::Z), 0.5, epsilon = 1e-3);
        // A glaze's directions are its substrate's (its mirror is the shader's to trace).
        let glazed = Bsdf::Glazed { ior: 1.5, substrate: Box::new(white.clone()) };
        assert_relative_eq!(sampled(&glazed, Vec3::Z), 0.5, epsilon = 1e-3);
        for distribution in [Distribution::Beckmann, Distribution::Ggx] {
            for alpha in [0.1, 0.5] {
                let lobe = Microfacet::new(distribution, alpha, 1.5);
                let glossy = Bsdf::Microfacet { diffuse: Rgb::BLACK, specular: Rgb::WHITE, lobe };
                let v = Vec3::new(0.6, 0.0, 0.8);
                let r = integral(&glossy, v).r;
                assert!(r > 0.02 && r <= 1.0, "{distribution:?} α {alpha}: {r}");
                let by_sampling = sampled(&glossy, v) as f32;
                assert_relative_eq!(by_sampling, r, max_relative = 0.03);
            }
        }
    }
}
