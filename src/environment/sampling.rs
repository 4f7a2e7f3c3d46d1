//! Importance sampling of the environment by its brightness: directions drawn with a
//! density proportional to the luminance the map sends, so that a small, bright lamp is
//! found by a few samples rather than by the rare reflection that happens to hit it.
//!
//! The map's texels are the cells of a [`Distribution2D`] weighted by
//! `Y̅(i, j)·dω(i, j)`: `Y̅` the mean over the texel's cell of the luminance the lookup
//! returns (the texel for nearest lookup; for bilinear lookup the separable kernel
//! `(⅛, ¾, ⅛)` over the texel and its neighbours, which is exactly the cell mean of the
//! interpolated map, so the density is positive wherever the lookup is), and `dω` the
//! texel's solid angle up to a constant: `sin θ` for an equirectangular map,
//! `(1 + u² + v²)^(−3/2)` at the texel centre for a face of the cross.
//!
//! Densities over the sphere follow from the density `p` over the distribution's square:
//! - equirectangular, `φ = 2πx − π`, `θ = πy`: `pdf(ω) = p / (2π²·sin θ)`;
//! - cross, 6 faces stacked as rows (`y·6 = face + (v + 1)/2`, `x = (u + 1)/2`), the face
//!   point `(u, v, 1)` at distance `r = √(1 + u² + v²)`: `pdf(ω) = p·r³ / 24`.

use super::distribution::Distribution2D;
use super::{Cubemap, Environment, Equirect, MapPoint, FACES};
use crate::math::{Rgb, Vec2, Vec3};
use crate::memory::try_with_capacity;
use crate::texture::Filter;
use std::f32::consts::PI;

/// A direction drawn by [`EnvSampling::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// The unit direction and its density per steradian.
    pub wi: Vec3,
    pub pdf: f32,
    /// Where it meets the map, for [`Environment::radiance`]: an equirect map's drawn
    /// point (`wi`'s coordinates but for rounding, without their `atan2` and `acos`).
    pub at: MapPoint,
}

/// A sampling distribution for one environment map.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvSampling {
    distribution: Distribution2D,
    /// Whether the map is a cross (else equirectangular).
    cross: bool,
}

/// Rec. 709 luminance `Y = 0.2126R + 0.7152G + 0.0722B`; 0 where negative or not finite.
pub fn luminance(c: Rgb) -> f32 {
    let y = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    if y.is_finite() && y > 0.0 {
        y
    } else {
        0.0
    }
}

/// The mean over texel `(i, j)`'s cell of what `filter` returns from the luminances
/// `lum(i, j)` (indices outside the map are resolved by `lum`, as the lookup resolves
/// them).
fn cell_mean(filter: Filter, i: i64, j: i64, lum: impl Fn(i64, i64) -> f32) -> f32 {
    const KERNEL: [(i64, f32); 3] = [(-1, 0.125), (0, 0.75), (1, 0.125)];
    match filter {
        Filter::Nearest => lum(i, j),
        Filter::Bilinear => {
            let lum = &lum;
            KERNEL
                .iter()
                .flat_map(|&(a, ka)| KERNEL.iter().map(move |&(b, kb)| ka * kb * lum(i + a, j + b)))
                .sum()
        }
    }
}

/// The luminance of every texel, fallibly allocated.
fn luminances(n: usize, texel: impl Fn(usize) -> Rgb) -> Result<Vec<f32>, String> {
    let mut lum = try_with_capacity(n, "the environment's luminance")?;
    lum.extend((0..n).map(|k| luminance(texel(k))));
    Ok(lum)
}

impl EnvSampling {
    /// The distribution of `env`; `None` when the map is black everywhere (or scaled by 0).
    /// Fails when its memory cannot be had.
    pub fn new(env: &Environment) -> Result<Option<EnvSampling>, String> {
        let distribution = match env {
            Environment::Equirect(_, scale) | Environment::Cross(Cubemap { scale, .. }) if *scale <= 0.0 => {
                return Ok(None)
            }
            Environment::Equirect(map, _) => equirect_distribution(map)?,
            Environment::Cross(cross) => cross_distribution(cross)?,
        };
        let cross = matches!(env, Environment::Cross(_));
        Ok(distribution.map(|distribution| EnvSampling { distribution, cross }))
    }

    /// A unit direction drawn from `u ∈ [0, 1)²` with its density per steradian; `None`
    /// on the rare sample whose density cannot be stated (at an equirect map's poles).
    pub fn sample(&self, u: Vec2) -> Option<EnvSample> {
        let (at, p) = self.distribution.sample(u);
        let (wi, pdf, at) = if self.cross {
            let face = ((at.y * 6.0) as usize).min(5);
            let (u, v) = (2.0 * at.x - 1.0, 2.0 * (at.y * 6.0 - face as f32) - 1.0);
            let wi = (FACES[face].2)(u, v).normalize();
            (wi, cross_pdf(p, u, v), MapPoint { d: wi, u: 0.0, v: 0.0 })
        } else {
            let (phi, theta) = (2.0 * PI * at.x - PI, PI * at.y);
            let (sin_t, cos_t) = theta.sin_cos();
            if sin_t <= 0.0 {
                return None;
            }
            let wi = Vec3::new(sin_t * phi.sin(), cos_t, -sin_t * phi.cos());
            (wi, equirect_pdf(p, sin_t), MapPoint { d: wi, u: at.x, v: at.y })
        };
        (pdf > 0.0 && pdf.is_finite()).then_some(EnvSample { wi, pdf, at })
    }

    /// The density per steradian of [`EnvSampling::sample`] drawing direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let d = d.normalize_or_zero();
        if self.cross {
            let (face, u, v) = Cubemap::face_coords(d);
            let at = Vec2::new((u + 1.0) / 2.0, (face as f32 + (v + 1.0) / 2.0) / 6.0);
            cross_pdf(self.distribution.pdf(at), u, v)
        } else {
            self.equirect_pdf_at(d, Equirect::coords(d))
        }
    }

    /// The density at unit direction `d` of an equirect map, at its coordinates `(u, v)`.
    fn equirect_pdf_at(&self, d: Vec3, (u, v): (f32, f32)) -> f32 {
        let sin_t = Vec2::new(d.x, d.z).length(); // precise near the poles, unlike √(1 − y²)
        if sin_t <= 0.0 {
            return 0.0;
        }
        equirect_pdf(self.distribution.pdf(Vec2::new(u, v)), sin_t)
    }

    /// [`EnvSampling::pdf`] at the point where a direction meets the map.
    pub fn pdf_at(&self, at: &MapPoint) -> f32 {
        if self.cross {
            self.pdf(at.d)
        } else {
            self.equirect_pdf_at(at.d, (at.u, at.v))
        }
    }

    /// Asks for what [`EnvSampling::pdf_at`] will read at `at` (an equirect map's density
    /// of its cell).
    pub fn prefetch(&self, at: &MapPoint) {
        if !self.cross {
            self.distribution.prefetch(Vec2::new(at.u, at.v));
        }
    }
}

/// The density per steradian at face point `(u, v)` of the cross from the density `p`
/// over the distribution's square: `p·r³/24`, `r² = 1 + u² + v²`.
fn cross_pdf(p: f32, u: f32, v: f32) -> f32 {
    let r2 = 1.0 + u * u + v * v;
    p * r2 * r2.sqrt() / 24.0
}

/// The density per steradian at polar angle `θ` of an equirect map from the density `p`
/// over the distribution's square: `p/(2π²·sin θ)`.
fn equirect_pdf(p: f32, sin_t: f32) -> f32 {
    p / (2.0 * PI * PI * sin_t)
}

/// Texel `(i, j)` weighted by its cell's mean luminance times `sin θ` at its centre.
fn equirect_distribution(map: &Equirect) -> Result<Option<Distribution2D>, String> {
    let (w, h) = (map.image.width as usize, map.image.height as usize);
    let lum = luminances(w * h, |k| map.image.pixels[k])?;
    let at = |i: i64, j: i64| lum[map.texel(i, j)];
    Distribution2D::new(w, h, |i, j| {
        let sin_t = (PI * (j as f32 + 0.5) / h as f32).sin();
        cell_mean(map.filter, i as i64, j as i64, at) * sin_t
    })
}

/// Face texels as rows `face·bs + iv`, columns `iu`, weighted by the cell's mean
/// luminance (clamped to the face, as the lookup) times `(1 + u² + v²)^(−3/2)`.
fn cross_distribution(cross: &Cubemap) -> Result<Option<Distribution2D>, String> {
    let (bs, pfm) = (cross.face, &cross.pfm);
    let lum = luminances(pfm.width * pfm.height, |k| pfm.get(k % pfm.width, k / pfm.width))?;
    Distribution2D::new(bs, 6 * bs, |iu, row| {
        let (face, iv) = (row / bs, row % bs);
        let at = |i: i64, j: i64| {
            let (x, y) = cross.texel(face, i, j);
            lum[y * pfm.width + x]
        };
        let centre = |k: usize| (k as f32 + 0.5) / bs as f32 * 2.0 - 1.0;
        let r2 = 1.0 + centre(iu).powi(2) + centre(iv).powi(2);
        cell_mean(cross.filter, iu as i64, iv as i64, at) / (r2 * r2.sqrt())
    })
}

#[cfg(test)]
mod tests;
