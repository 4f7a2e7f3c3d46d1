//! The environment's sampling distribution against its own density: a χ² test of drawn
//! directions and the density integrating to 1 over the sphere, for both map layouts and
//! both filters.

use super::*;
use crate::image::{Image, Pfm};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI as PI64;

/// A 32×16 equirect map: a smooth gradient, a black band (rows 12–13) and a lamp of
/// 200× the mean at texel (20, 5).
fn equirect(filter: Filter) -> Environment {
    let (w, h) = (32, 16);
    let mut image = Image::new(w, h);
    for (k, p) in image.pixels.iter_mut().enumerate() {
        let (i, j) = ((k % w as usize) as f32, (k / w as usize) as u32);
        *p = if (12..14).contains(&j) { Rgb::BLACK } else { Rgb::new(0.5 + i / 32.0, 1.0, 0.2 * j as f32) };
    }
    image.pixels[5 * w as usize + 20] = Rgb::splat(200.0);
    Environment::Equirect(Equirect { image, filter }, 0.7)
}

/// A cross with faces of 6 texels: each face its own brightness, a lamp on +Y.
fn cross(filter: Filter) -> Environment {
    let bs = 6;
    let (w, h) = (3 * bs, 4 * bs);
    let mut data = vec![0.0; 3 * w * h];
    for row in 0..h {
        for x in 0..w {
            let v = (1 + x / bs + 3 * (row / bs)) as f32 * (1.0 + (x % bs) as f32 / 10.0);
            data[3 * (row * w + x)..3 * (row * w + x) + 3].copy_from_slice(&[v, v, 0.5 * v]);
        }
    }
    let lamp = 3 * ((3 * bs + 2) * w + bs + 4); // face +Y at (col 1, row 3), texel (4, 2)
    data[lamp..lamp + 3].copy_from_slice(&[500.0; 3]);
    let mut c = Cubemap::new(Pfm { width: w, height: h, data }, 2.0).unwrap();
    c.filter = filter;
    Environment::Cross(c)
}

fn maps() -> Vec<(&'static str, Environment)> {
    vec![
        ("equirect nearest", equirect(Filter::Nearest)),
        ("equirect bilinear", equirect(Filter::Bilinear)),
        ("cross nearest", cross(Filter::Nearest)),
        ("cross bilinear", cross(Filter::Bilinear)),
    ]
}

/// The map's texel cells as χ² bins: the bin of a direction, and per bin the integral of
/// `pdf(ω)` over its cell by the midpoint rule in the map's own coordinates with the
/// exact Jacobian (`pdf·dω` is constant over a cell there, so the rule is exact).
struct Bins {
    count: usize,
    bin: Box<dyn Fn(Vec3) -> usize>,
    expected: Vec<f64>,
}

fn bins(env: &Environment, s: &EnvSampling) -> Bins {
    let q = 4; // quadrature points per cell and axis
    match env {
        Environment::Equirect(map, _) => {
            let (w, h) = (map.image.width as usize, map.image.height as usize);
            let mut expected = vec![0.0; w * h];
            let (du, dv) = (1.0 / (w * q) as f64, 1.0 / (h * q) as f64);
            for a in 0..w * q {
                for b in 0..h * q {
                    let (u, v) = ((a as f64 + 0.5) * du, (b as f64 + 0.5) * dv);
                    let (phi, theta) = (2.0 * PI64 * u - PI64, PI64 * v);
                    let d = Vec3::new(
                        (theta.sin() * phi.sin()) as f32,
                        theta.cos() as f32,
                        (-theta.sin() * phi.cos()) as f32,
                    );
                    // dω = sin θ dθ dφ = 2π² sin θ du dv
                    let jacobian = 2.0 * PI64 * PI64 * theta.sin();
                    expected[(b / q) * w + a / q] += f64::from(s.pdf(d)) * jacobian * du * dv;
                }
            }
            let bin = Box::new(move |d: Vec3| {
                let (u, v) = Equirect::coords(d);
                ((v * h as f32) as usize).min(h - 1) * w + ((u * w as f32) as usize).min(w - 1)
            });
            Bins { count: w * h, bin, expected }
        }
        Environment::Cross(c) => {
            let bs = c.face;
            let mut expected = vec![0.0; 6 * bs * bs];
            let step = 2.0 / (bs * q) as f64;
            for (face, &(_, _, direction)) in FACES.iter().enumerate() {
                for a in 0..bs * q {
                    for b in 0..bs * q {
                        let (u, v) = (-1.0 + (a as f64 + 0.5) * step, -1.0 + (b as f64 + 0.5) * step);
                        let r2 = 1.0 + u * u + v * v;
                        let d = direction(u as f32, v as f32).normalize();
                        // dω = du dv / r³
                        let k = (face * bs + b / q) * bs + a / q;
                        expected[k] += f64::from(s.pdf(d)) * step * step / (r2 * r2.sqrt());
                    }
                }
            }
            let bin = Box::new(move |d: Vec3| {
                let (face, u, v) = Cubemap::face_coords(d);
                let cell = |x: f32| (((x + 1.0) / 2.0 * bs as f32) as usize).min(bs - 1);
                (face * bs + cell(v)) * bs + cell(u)
            });
            Bins { count: 6 * bs * bs, bin, expected }
        }
    }
}

/// Pearson's χ² of `observed` against `expected` counts, bins with fewer than 5 expected
/// pooled, and the number of degrees of freedom.
fn chi2(observed: &[f64], expected: &[f64]) -> (f64, usize) {
    let (mut stat, mut dof) = (0.0, 0);
    let (mut pooled_o, mut pooled_e) = (0.0, 0.0);
    for (o, e) in observed.iter().zip(expected) {
        if *e < 5.0 {
            (pooled_o, pooled_e) = (pooled_o + o, pooled_e + e);
        } else {
            stat += (o - e).powi(2) / e;
            dof += 1;
        }
    }
    if pooled_e > 0.0 {
        stat += (pooled_o - pooled_e).powi(2) / pooled_e;
        dof += 1;
    }
    (stat, dof - 1)
}

/// The χ² value exceeded with probability 10⁻⁵ for `k` degrees of freedom
/// (Wilson–Hilferty: `k·(1 − 2/(9k) + z·√(2/(9k)))³`, `z = 4.265`).
fn chi2_critical(k: usize) -> f64 {
    let k = k as f64;
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + 4.265 * a.sqrt()).powi(3)
}

#[test]
fn drawn_directions_follow_the_density_chi_square() {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(15);
    for (name, env) in maps() {
        let s = EnvSampling::new(&env).unwrap().unwrap();
        let b = bins(&env, &s);
        let total: f64 = b.expected.iter().sum();
        assert!((total - 1.0).abs() < 1e-4, "{name}: the cells hold {total} of the density");
        let n = 400_000;
        let mut observed = vec![0.0; b.count];
        for _ in 0..n {
            let drawn = s.sample(Vec2::new(rng.gen(), rng.gen())).expect("a direction");
            let (d, pdf) = (drawn.wi, drawn.pdf);
            assert!((d.length() - 1.0).abs() < 1e-5, "{name}: unit directions");
            let again = s.pdf(d);
            let (radiance, looked_up) = (env.radiance(&drawn.at), env.lookup(d));
            let tolerance = 1e-3 * looked_up.max_channel().max(1.0);
            assert!(
                radiance.to_array().iter().zip(looked_up.to_array()).all(|(a, b)| (a - b).abs() <= tolerance),
                "{name}: the drawn point's radiance {radiance:?}, the direction's {looked_up:?}"
            );
            let at = env.locate(d);
            assert_eq!((env.radiance(&at), s.pdf_at(&at)), (looked_up, again), "{name}: one point, both");
            assert!(
                (pdf - again).abs() <= 2e-3 * pdf,
                "{name}: sample says {pdf}, pdf() says {again} at {d}"
            );
            observed[(b.bin)(d)] += 1.0;
        }
        let expected: Vec<f64> = b.expected.iter().map(|e| e * n as f64).collect();
        let (stat, dof) = chi2(&observed, &expected);
        assert!(stat < chi2_critical(dof), "{name}: χ² = {stat:.1} with {dof} degrees of freedom");
    }
}

#[test]
fn the_density_integrates_to_one_over_the_sphere() {
    // The midpoint rule in (z = cos θ, φ), dω = dz dφ: independent of either layout.
    let (nz, nphi) = (1000, 2000);
    for (name, env) in maps() {
        let s = EnvSampling::new(&env).unwrap().unwrap();
        let mut sum = 0.0;
        for a in 0..nz {
            let z = -1.0 + (a as f64 + 0.5) * 2.0 / nz as f64;
            let r = (1.0 - z * z).sqrt();
            for b in 0..nphi {
                let phi = (b as f64 + 0.5) * 2.0 * PI64 / nphi as f64;
                let d = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                sum += f64::from(s.pdf(d));
            }
        }
        let integral = sum * (2.0 / nz as f64) * (2.0 * PI64 / nphi as f64);
        assert!((integral - 1.0).abs() < 2e-3, "{name}: ∫ pdf dω = {integral}");
    }
}

#[test]
fn the_density_follows_the_brightness() {
    for (name, env) in maps() {
        let s = EnvSampling::new(&env).unwrap().unwrap();
        // pdf ∝ L wherever the filtered map is smooth: L/pdf is the same in any two such
        // directions (inside the same face for the cross, away from the lamp).
        let ratio = |d: Vec3| luminance(env.lookup(d)) / s.pdf(d);
        let (a, b) = match env {
            Environment::Equirect(..) => (Vec3::new(0.3, -0.1, 0.9), Vec3::new(-0.2, 0.5, 0.8)),
            Environment::Cross(_) => (Vec3::new(0.1, 0.2, -1.0), Vec3::new(-0.2, -0.1, -1.0)),
        };
        let (ra, rb) = (ratio(a.normalize()), ratio(b.normalize()));
        assert!((ra / rb - 1.0).abs() < 0.25, "{name}: L/pdf {ra} vs {rb}");
    }
    // The lamp texel of the equirect map (200 of about 1.6 mean) draws most samples.
    let env = equirect(Filter::Nearest);
    let s = EnvSampling::new(&env).unwrap().unwrap();
    let lamp = (0..10_000)
        .filter_map(|k| {
            s.sample(Vec2::new((k % 100) as f32 / 100.0 + 0.005, (k / 100) as f32 / 100.0 + 0.005))
        })
        .filter(|drawn| luminance(env.lookup(drawn.wi)) > 100.0)
        .count();
    assert!(lamp > 2_000, "{lamp} of 10 000 samples found the lamp");
}

#[test]
fn black_or_unscaled_maps_have_nothing_to_sample() {
    let black = Environment::Equirect(Equirect { image: Image::new(8, 4), filter: Filter::Bilinear }, 1.0);
    assert_eq!(EnvSampling::new(&black), Ok(None));
    let Environment::Equirect(map, _) = equirect(Filter::Nearest) else { unreachable!() };
    assert_eq!(EnvSampling::new(&Environment::Equirect(map, 0.0)), Ok(None));
}
