//! Metal: a conductor with a complex refractive index `η + iκ` per R, G, B (ray2's
//! extension; the assignment names it, the format had none).
//!
//! ```xml
//! <shader name="gold" type="Metal">
//!   <eta>0.18299 0.42108 1.3734</eta><k>3.4242 2.3459 1.7704</k>
//!   <roughness>0.25</roughness>   <!-- optional: a rough, glossy metal -->
//! </shader>
//! ```
//! A smooth metal (no `roughness`, or 0) is a tinted mirror: one reflected ray weighted
//! per channel by the conductor's Fresnel reflectance `F(n·v)`; point lights leave no
//! highlight on it, as on Glass. With a Beckmann `roughness` `m > 0` it is the microfacet
//! conductor `f(v, l) = F(v·h)·D(h)·G/(4·nv·nl)` (normalized Beckmann `D`, the
//! Cook–Torrance `G`): lights give `f·E·nl`, and each eye sample traces one reflected ray
//! whose microfacet normal is drawn from `D(h)·nh` (glossy reflections that converge as
//! `<samples>` grows).

use super::cook_torrance::{beckmann, shadowing};
use super::{Continuation, Drawn};
use crate::math::{reflect, Rgb, Vec2, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct Metal {
    pub eta: Rgb,
    pub k: Rgb,
    /// Beckmann roughness of the highlight; 0 for none.
    pub roughness: f32,
}

/// The unpolarized reflectance of a conductor of index `η + iκ` for light arriving at
/// `cos θ` (exact Fresnel equations, in the real form of PBRT's `FrConductor`):
///
/// ```text
/// s² = 1 − cos²θ,  t₀ = η² − κ² − s²,  a²+b² = √(t₀² + 4η²κ²),  a = √((a²+b² + t₀)/2)
/// Rs = (a²+b² + cos²θ − 2a·cosθ) / (a²+b² + cos²θ + 2a·cosθ)
/// Rp = Rs · (cos²θ(a²+b²) + s⁴ − 2a·cosθ·s²) / (cos²θ(a²+b²) + s⁴ + 2a·cosθ·s²)
/// F  = (Rs + Rp)/2
/// ```
/// At normal incidence `F = ((η − 1)² + κ²)/((η + 1)² + κ²)`; at grazing incidence 1.
pub fn conductor_fresnel(cos_theta: f32, eta: f32, k: f32) -> f32 {
    let c = cos_theta.clamp(0.0, 1.0);
    let (c2, s2) = (c * c, 1.0 - c * c);
    let t0 = eta * eta - k * k - s2;
    let a2b2 = (t0 * t0 + 4.0 * eta * eta * k * k).sqrt();
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let (t1, t2) = (a2b2 + c2, 2.0 * a * c);
    let rs = (t1 - t2) / (t1 + t2);
    let (t3, t4) = (c2 * a2b2 + s2 * s2, t2 * s2);
    let rp = rs * (t3 - t4) / (t3 + t4);
    0.5 * (rs + rp)
}

impl Metal {
    /// `F` per channel at `cos θ`.
    pub fn reflectance(&self, cos_theta: f32) -> Rgb {
        let f = |eta: f32, k: f32| conductor_fresnel(cos_theta, eta, k);
        Rgb::new(f(self.eta.r, self.k.r), f(self.eta.g, self.k.g), f(self.eta.b, self.k.b))
    }

    /// The BRDF `F(v·h)·D(h)·G/(4·nv·nl)` of a rough metal, `h = normalize(v + l)`, with
    /// `D` the normalized `beckmann` distribution and `G` Cook–Torrance's `shadowing`;
    /// 0 where `nv`, `nl`, `nh` or `vh` is not positive.
    pub fn brdf(&self, n: Vec3, v: Vec3, l: Vec3) -> Rgb {
        let h = (v + l).normalize_or_zero();
        let (nv, nl, nh, vh) = (n.dot(v), n.dot(l), n.dot(h), v.dot(h));
        if nv <= 0.0 || nl <= 0.0 || nh <= 0.0 || vh <= 0.0 {
            return Rgb::BLACK;
        }
        let dg = beckmann(nh, self.roughness) * shadowing(nh, nv, nl, vh);
        self.reflectance(vh) * (dg / (4.0 * nv * nl))
    }

    /// Light from a light at `l` with irradiance `e`: `f(v, l)·E·nl` (none when smooth).
    pub fn direct(&self, n: Vec3, v: Vec3, l: Vec3, e: Rgb) -> Rgb {
        if self.roughness <= 0.0 {
            return Rgb::BLACK;
        }
        self.brdf(n, v, l) * e * n.dot(l)
    }

    /// The reflected ray (none from behind the surface). Smooth: `2(v·n)n − v`, weighted
    /// `F(n·v)`. Rough: `l = 2(v·h)h − v` about a microfacet normal `h` drawn from
    /// `D(h)·nh` with `u ∈ [0, 1)²` (`tan²θh = −m²·ln(1 − u₀)`, `φ = 2πu₁`), weighted
    /// `f·nl/pdf = F(v·h)·G·vh/(nv·nh)` (the pdf of `l` is `D·nh/(4·vh)`); none when `l`
    /// falls below the surface.
    pub fn continuations(&self, n: Vec3, v: Vec3, u: Vec2, out: &mut dyn FnMut(Continuation)) {
        let nv = n.dot(v);
        if nv <= 0.0 {
            return;
        }
        if self.roughness <= 0.0 {
            out(Continuation::delta(reflect(v, n), self.reflectance(nv)));
            return;
        }
        let tan2 = -self.roughness * self.roughness * (1.0 - u.x).ln();
        let cos_h = 1.0 / (1.0 + tan2).sqrt();
        let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * u.y;
        let (t, b) = n.any_orthonormal_pair();
        let h = (t * phi.cos() + b * phi.sin()) * sin_h + n * cos_h;
        let l = reflect(v, h);
        let (nl, vh) = (n.dot(l), v.dot(h));
        if nl <= 0.0 || vh <= 0.0 {
            return;
        }
        let g = shadowing(cos_h, nv, nl, vh);
        let drawn = Drawn::Power(self.pdf(cos_h, vh));
        let weight = self.reflectance(vh) * (g * vh / (nv * cos_h));
        out(Continuation { dir: l, weight, drawn, emission_only: false });
    }

    /// The rough lobe towards `l`: `f(v, l)·nl` and the density per steradian
    /// [`Metal::continuations`] draws `l` with, `D(h)·nh/(4·vh)` (0 where `l` or `h` is
    /// below the surface or `v·h ≤ 0`).
    pub fn lobe(&self, n: Vec3, v: Vec3, l: Vec3) -> (Rgb, f32) {
        let h = (v + l).normalize_or_zero();
        let (nh, vh) = (n.dot(h), v.dot(h));
        if nh <= 0.0 || vh <= 0.0 || n.dot(l) <= 0.0 {
            return (Rgb::BLACK, 0.0);
        }
        (self.brdf(n, v, l) * n.dot(l), self.pdf(nh, vh))
    }

    /// The density per steradian of a reflected direction whose microfacet normal `h` was
    /// drawn from `D(h)·nh`: `D(h)·nh/(4·vh)` (the Jacobian of `l = 2(v·h)h − v` is
    /// `1/(4·vh)`).
    fn pdf(&self, nh: f32, vh: f32) -> f32 {
        beckmann(nh, self.roughness) * nh / (4.0 * vh)
    }

    /// Whether reflections need a random sample (a rough metal).
    pub fn samples_directions(&self) -> bool {
        self.roughness > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// The Fresnel equations in complex form: with `ñ = η + iκ` and
    /// `ñ·cos θt = √(ñ² − sin²θ)`, `rs = (cos θ − ñ cos θt)/(cos θ + ñ cos θt)`,
    /// `rp = (ñ² cos θ − ñ cos θt)/(ñ² cos θ + ñ cos θt)`, `F = (|rs|² + |rp|²)/2`.
    fn complex_fresnel(cos_theta: f64, eta: f64, k: f64) -> f64 {
        let n = Complex64::new(eta, k);
        let sin2 = 1.0 - cos_theta * cos_theta;
        let nt = (n * n - sin2).sqrt();
        let rs = (cos_theta - nt) / (cos_theta + nt);
        let rp = (n * n * cos_theta - nt) / (n * n * cos_theta + nt);
        0.5 * (rs.norm_sqr() + rp.norm_sqr())
    }

    /// Name, η, κ, published reflectance at normal incidence.
    type Measured = (&'static str, [f32; 3], [f32; 3], [f32; 3]);

    /// RGB indices of gold, silver, copper and aluminium (fits to measured spectra,
    /// as published for renderers by C. Hindefjord), and the linear reflectances at
    /// normal incidence N. Hoffman's "Physics and Math of Shading" (SIGGRAPH 2015 course;
    /// also Real-Time Rendering, 4th ed., table 9.2) lists for them.
    const METALS: [Measured; 4] = [
        ("gold", [0.18299, 0.42108, 1.3734], [3.4242, 2.3459, 1.7704], [1.00, 0.71, 0.29]),
        ("silver", [0.15943, 0.14512, 0.13547], [3.9291, 3.19, 2.3808], [0.95, 0.93, 0.88]),
        ("copper", [0.27105, 0.67693, 1.3164], [3.6092, 2.6248, 2.2921], [0.95, 0.64, 0.54]),
        ("aluminium", [1.3456, 0.96521, 0.61722], [7.4746, 6.3995, 5.3031], [0.91, 0.92, 0.92]),
    ];

    #[test]
    fn matches_the_complex_fresnel_equations_at_every_angle() {
        for (name, eta, k, _) in METALS {
            for c in 0..3 {
                for i in 0..=90 {
                    let cos = (f64::from(i) * std::f64::consts::PI / 180.0).cos();
                    let exact = complex_fresnel(cos, f64::from(eta[c]), f64::from(k[c]));
                    let ours = f64::from(conductor_fresnel(cos as f32, eta[c], k[c]));
                    assert!((ours - exact).abs() < 2e-5, "{name} channel {c} at {i}°: {ours} vs {exact}");
                }
            }
        }
    }

    #[test]
    fn normal_incidence_matches_published_reflectances() {
        for (name, eta, k, published) in METALS {
            let metal = Metal { eta: Rgb::from_array(eta), k: Rgb::from_array(k), roughness: 0.0 };
            let r = metal.reflectance(1.0).to_array();
            for c in 0..3 {
                let closed = ((eta[c] - 1.0).powi(2) + k[c] * k[c]) / ((eta[c] + 1.0).powi(2) + k[c] * k[c]);
                assert!((r[c] - closed).abs() < 1e-6, "{name}");
                // The published values reduce spectra to RGB differently: within 0.1.
                assert!(
                    (r[c] - published[c]).abs() < 0.1,
                    "{name} channel {c}: {} vs {}",
                    r[c],
                    published[c]
                );
            }
        }
    }

    #[test]
    fn grazing_light_is_reflected_whole_and_gold_stays_gold() {
        for (_, eta, k, _) in METALS {
            for c in 0..3 {
                assert!((conductor_fresnel(0.0, eta[c], k[c]) - 1.0).abs() < 1e-6);
                // Towards grazing, every channel rises to 1 (past the dip near 80°).
                assert!(conductor_fresnel(0.01, eta[c], k[c]) > conductor_fresnel(1.0, eta[c], k[c]));
            }
        }
        let (_, eta, k, _) = METALS[0];
        let gold = Metal { eta: Rgb::from_array(eta), k: Rgb::from_array(k), roughness: 0.0 };
        let f = gold.reflectance(1.0);
        assert!(f.r > f.g && f.g > f.b, "gold reflects red best: {f:?}");
    }

    fn copper(roughness: f32) -> Metal {
        let (_, eta, k, _) = METALS[2];
        Metal { eta: Rgb::from_array(eta), k: Rgb::from_array(k), roughness }
    }

    #[test]
    fn smooth_metal_is_a_tinted_mirror() {
        let copper = copper(0.0);
        let v = Vec3::new(1.0, 1.0, 0.0).normalize();
        let mut rays = Vec::new();
        copper.continuations(Vec3::Y, v, Vec2::ZERO, &mut |c| rays.push(c));
        assert_eq!(rays.len(), 1);
        assert!((rays[0].dir - Vec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        assert_eq!(rays[0].weight, copper.reflectance(v.dot(Vec3::Y)));
        let l = Vec3::new(-1.0, 1.0, 0.0).normalize();
        assert_eq!(copper.direct(Vec3::Y, v, l, Rgb::WHITE), Rgb::BLACK);
        assert!(!copper.samples_directions());
    }

    /// `∫ f(v, l)·nl dω` over the hemisphere, by the midpoint rule in (θ, φ).
    fn albedo_by_quadrature(m: &Metal, v: Vec3) -> f64 {
        let (nt, np) = (1500, 1500);
        let (dt, dp) = (std::f64::consts::FRAC_PI_2 / nt as f64, std::f64::consts::TAU / np as f64);
        let mut sum = 0.0;
        for i in 0..nt {
            let theta = (i as f64 + 0.5) * dt;
            for j in 0..np {
                let phi = (j as f64 + 0.5) * dp;
                let l = Vec3::new(
                    (theta.sin() * phi.cos()) as f32,
                    theta.cos() as f32,
                    (theta.sin() * phi.sin()) as f32,
                );
                sum += f64::from(m.brdf(Vec3::Y, v, l).r) * theta.cos() * theta.sin() * dt * dp;
            }
        }
        sum
    }

    #[test]
    fn sampled_reflections_estimate_the_brdf_integral() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for (roughness, angle) in [(0.3f32, 30.0f32), (0.6, 60.0)] {
            let m = copper(roughness);
            let a = angle.to_radians();
            let v = Vec3::new(a.sin(), a.cos(), 0.0);
            let exact = albedo_by_quadrature(&m, v);
            let n = 400_000;
            let mut values = Vec::with_capacity(n);
            for _ in 0..n {
                let mut w = 0.0;
                m.continuations(Vec3::Y, v, Vec2::new(rng.gen(), rng.gen()), &mut |c| {
                    w = f64::from(c.weight.r)
                });
                values.push(w);
            }
            let mean = values.iter().sum::<f64>() / n as f64;
            let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let sigma = (var / n as f64).sqrt();
            assert!(
                (mean - exact).abs() < 4.0 * sigma + 2e-3 * exact,
                "m {roughness}, {angle}°: {mean} vs {exact} (σ {sigma})"
            );
            assert!(exact > 0.5 && exact < 1.0, "a rough copper reflects most light: {exact}");
        }
    }

    #[test]
    fn the_lobe_states_the_density_its_samples_are_drawn_with() {
        let m = copper(0.25);
        let v = Vec3::new(0.5, 1.0, 0.2).normalize();
        for k in 0..200 {
            let u = Vec2::new((k % 20) as f32 / 20.0 + 0.01, (k / 20) as f32 / 10.0 + 0.03);
            m.continuations(Vec3::Y, v, u, &mut |c| {
                let (f, pdf) = m.lobe(Vec3::Y, v, c.dir);
                let Drawn::Power(drawn) = c.drawn else { panic!("{u}: {:?}", c.drawn) };
                assert!((drawn - pdf).abs() <= 1e-4 * pdf, "{u}: {drawn} vs {pdf}");
                // The sample's weight is f·nl/pdf.
                assert!((c.weight.g - f.g / pdf).abs() <= 1e-4 * c.weight.g, "{u}");
            });
        }
        assert_eq!(m.lobe(Vec3::Y, v, -Vec3::Y), (Rgb::BLACK, 0.0), "nothing below the surface");
    }

    #[test]
    fn rough_metal_highlights_lights_with_its_brdf() {
        let m = copper(0.2);
        let v = Vec3::new(1.0, 1.0, 0.0).normalize();
        let mirror = Vec3::new(-1.0, 1.0, 0.0).normalize();
        let l = m.direct(Vec3::Y, v, mirror, Rgb::WHITE);
        assert!((l.r - m.brdf(Vec3::Y, v, mirror).r * mirror.y).abs() < 1e-6);
        let off = Vec3::new(-0.2, 1.0, 0.3).normalize();
        assert!(m.direct(Vec3::Y, v, off, Rgb::WHITE).r < l.r, "the highlight peaks at the mirror direction");
        assert!(m.samples_directions());
        // Almost smooth: the sampled ray is the mirror ray with weight F(n·v).
        let nearly = copper(1e-3);
        let mut rays = Vec::new();
        nearly.continuations(Vec3::Y, v, Vec2::new(0.5, 0.3), &mut |c| rays.push(c));
        assert!((rays[0].dir - mirror).length() < 1e-2);
        assert!((rays[0].weight.r - nearly.reflectance(v.y).r).abs() < 1e-3);
    }
}
