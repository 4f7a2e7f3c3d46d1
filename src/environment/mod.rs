//! The environment: the colour of rays that miss everything (docs/scene-format.md §8).
//!
//! ```xml
//! <cubemap><filename>kitchen.pfm</filename><scaleFactor>2</scaleFactor></cubemap>
//! <cubemap><filename>studio.hdr</filename></cubemap>   <!-- .hdr / .exr: equirectangular -->
//! ```
//! A `.pfm` file is the original 3×4 cross ([`Cubemap`], nearest lookup by default); an
//! `.hdr` or `.exr` file is read as an equirectangular map ([`Equirect`], bilinear by
//! default). `<filter>nearest|bilinear</filter>` chooses (as for textures).
//! The PFM holds a vertical cross 3 faces wide and 4 tall (face size `bs = width/3`).
//! Counting rows from the first row stored in the file (PFM stores bottom-up), the faces
//! sit at (column, row): +X (2,2), −X (0,2), +Y (1,3), −Y (1,1), +Z (1,0), −Z (1,2).
//! Seen top-down this is the usual cross: +Y on top; −X, −Z, +X; −Y; +Z upside down.

mod distribution;
mod sampling;

pub use sampling::{luminance, EnvSample, EnvSampling};

use crate::image::{Image, Pfm};
use crate::math::{Rgb, Vec3};
use crate::texture::Filter;

/// A face of the cross: (column, row in file order, the direction at face coordinates
/// `u, v` in [−1, 1]).
pub type Face = (usize, usize, fn(f32, f32) -> Vec3);

/// The six faces: the inverse of [`Cubemap::lookup`]'s projection.
pub const FACES: [Face; 6] = [
    (2, 2, |u, v| Vec3::new(1.0, v, u)),   // +X: u = z/x, v = y/|x|
    (0, 2, |u, v| Vec3::new(-1.0, v, -u)), // −X
    (1, 3, |u, v| Vec3::new(u, 1.0, v)),   // +Y: u = x/|y|, v = z/y
    (1, 1, |u, v| Vec3::new(u, -1.0, -v)), // −Y
    (1, 0, |u, v| Vec3::new(u, -v, 1.0)),  // +Z: u = x/|z|, v = −y/z
    (1, 2, |u, v| Vec3::new(u, v, -1.0)),  // −Z
];

/// An environment map and the factor applied to every lookup.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    Cross(Cubemap),
    Equirect(Equirect, f32),
}

/// Where a direction meets a map, found once for its lookup ([`Environment::radiance`]),
/// its sampling density ([`EnvSampling::pdf_at`]) and the prefetch of both: an equirect
/// map's coordinates of the unit direction (an `atan2` and an `acos`); a cross's direction
/// as given (its face coordinates are a few divisions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapPoint {
    d: Vec3,
    u: f32,
    v: f32,
}

impl Environment {
    /// The radiance arriving from direction `d`.
    pub fn lookup(&self, d: Vec3) -> Rgb {
        self.radiance(&self.locate(d))
    }

    /// Where direction `d` meets the map.
    pub fn locate(&self, d: Vec3) -> MapPoint {
        match self {
            Environment::Cross(_) => MapPoint { d, u: 0.0, v: 0.0 },
            Environment::Equirect(..) => {
                let d = d.normalize_or_zero();
                let (u, v) = Equirect::coords(d);
                MapPoint { d, u, v }
            }
        }
    }

    /// The radiance arriving from the direction of `at`.
    pub fn radiance(&self, at: &MapPoint) -> Rgb {
        match self {
            Environment::Cross(c) => c.lookup(at.d),
            Environment::Equirect(e, scale) => e.at(at.u, at.v) * *scale,
        }
    }

    /// Asks for the texels [`Environment::radiance`] will read at `at` (an equirect map's;
    /// a cross is read as it is).
    pub fn prefetch(&self, at: &MapPoint) {
        if let Environment::Equirect(e, _) = self {
            e.prefetch(at.u, at.v);
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Cubemap {
    pfm: Pfm,
    face: usize,
    scale: f32,
    pub filter: Filter,
}

impl Cubemap {
    /// A cubemap from a 3×4 cross with nearest lookup; `scale` multiplies every lookup.
    pub fn new(pfm: Pfm, scale: f32) -> Result<Cubemap, String> {
        let face = pfm.width / 3;
        if face == 0 || pfm.width != 3 * face || pfm.height != 4 * face {
            return Err(format!(
                "a cubemap must be a 3×4 cross (width = 3·face, height = 4·face), found {}×{}",
                pfm.width, pfm.height
            ));
        }
        Ok(Cubemap { pfm, face, scale, filter: Filter::Nearest })
    }

    /// The face `d` looks at (its index in [`FACES`]) and the face coordinates `u`, `v`
    /// in [−1, 1] it projects to: the dominant axis picks the face (docs/scene-format.md §8).
    pub fn face_coords(d: Vec3) -> (usize, f32, f32) {
        let a = d.abs();
        if a.x > a.y && a.x > a.z {
            (if d.x > 0.0 { 0 } else { 1 }, d.z / d.x, d.y / a.x)
        } else if a.y > a.z {
            (if d.y > 0.0 { 2 } else { 3 }, d.x / a.y, d.z / d.y)
        } else {
            (if d.z > 0.0 { 4 } else { 5 }, d.x / a.z, -d.y / d.z)
        }
    }

    /// The lookup in direction `d` (docs/scene-format.md §8): project to its face
    /// ([`Cubemap::face_coords`]); nearest is texel `iu = floor(bs(u + 1)/2)`,
    /// `iv = floor(bs(v + 1)/2)`, bilinear blends around `bs(u + 1)/2 − ½`; indices are
    /// clamped to the face (the original bled into neighbouring faces at the edges).
    pub fn lookup(&self, d: Vec3) -> Rgb {
        let (face, u, v) = Cubemap::face_coords(d);
        let bs = self.face as f32;
        let (x, y) = (bs * (u + 1.0) / 2.0 - 0.5, bs * (v + 1.0) / 2.0 - 0.5);
        self.filter.apply(x, y, |i, j| {
            let (x, y) = self.texel(face, i, j);
            self.pfm.get(x, y)
        }) * self.scale
    }

    /// The pixel of the cross that tap `(i, j)` of face `face` reads: clamped to the face.
    fn texel(&self, face: usize, i: i64, j: i64) -> (usize, usize) {
        let (col, row, _) = FACES[face];
        let on_face = |k: i64| k.clamp(0, self.face as i64 - 1) as usize;
        (on_face(i) + self.face * col, on_face(j) + self.face * row)
    }
}

/// An equirectangular (latitude–longitude) environment: the top row looks up (+y), the
/// left edge looks along −z and longitude grows towards +x: a direction `d` is at
/// `u = (atan2(d.x, −d.z) + π)/(2π)`, `v = acos(d.y)/π` (the layout of Poly Haven's maps).
#[derive(Clone, Debug, PartialEq)]
pub struct Equirect {
    pub image: Image,
    pub filter: Filter,
}

impl Equirect {
    /// The lookup in direction `d`: pixel `(i, j)` is centred at `x = u·W − ½ = i`,
    /// `y = v·H − ½ = j`; wrapping in longitude, clamped at the poles.
    pub fn lookup(&self, d: Vec3) -> Rgb {
        let (u, v) = Equirect::coords(d.normalize_or_zero());
        self.at(u, v)
    }

    /// The lookup at map coordinates `(u, v)` ([`Equirect::coords`]).
    pub fn at(&self, u: f32, v: f32) -> Rgb {
        let (x, y) = self.position(u, v);
        self.filter.apply(x, y, |i, j| self.image.pixels[self.texel(i, j)])
    }

    /// The pixel position of map coordinates `(u, v)`.
    fn position(&self, u: f32, v: f32) -> (f32, f32) {
        (u * self.image.width as f32 - 0.5, v * self.image.height as f32 - 0.5)
    }

    /// Asks for the two rows' texels that the lookup at `(u, v)` reads first (either
    /// filter reads within the 2×2 texels from `(⌊x⌋, ⌊y⌋)`).
    fn prefetch(&self, u: f32, v: f32) {
        let (x, y) = self.position(u, v);
        if x.is_finite() && y.is_finite() {
            let (i, j) = (x.floor() as i64, y.floor() as i64);
            crate::prefetch::prefetch(&self.image.pixels[self.texel(i, j)]);
            crate::prefetch::prefetch(&self.image.pixels[self.texel(i, j + 1)]);
        }
    }

    /// The index of the pixel that tap `(i, j)` reads: wrapping in longitude, clamped at
    /// the poles.
    fn texel(&self, i: i64, j: i64) -> usize {
        let (w, h) = (i64::from(self.image.width), i64::from(self.image.height));
        (j.clamp(0, h - 1) * w + i.rem_euclid(w)) as usize
    }

    /// The map coordinates `(u, v)` of unit direction `d`.
    pub fn coords(d: Vec3) -> (f32, f32) {
        use std::f32::consts::PI;
        ((d.x.atan2(-d.z) + PI) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
    }

    /// The 3×4 cross (docs/scene-format.md §8) with faces of `face` pixels, each pixel the
    /// map seen through its centre. The unused cells of the cross stay black. Fails when the cross
    /// would be larger than [`crate::image::MAX_PIXELS`] or its memory cannot be had.
    pub fn to_cross(&self, face: usize) -> Result<Pfm, String> {
        let (w, h) = (3 * face, 4 * face);
        if (w as u64).saturating_mul(h as u64) > crate::image::MAX_PIXELS {
            let max = crate::image::MAX_PIXELS;
            return Err(format!(
                "faces of {face} pixels make a {w}×{h} cross, more than the {max} pixels accepted"
            ));
        }
        let mut data = crate::memory::try_vec(3 * w * h, 0.0, "the cross")?;
        for (col, row, direction) in FACES {
            for iv in 0..face {
                for iu in 0..face {
                    let u = (iu as f32 + 0.5) / face as f32 * 2.0 - 1.0;
                    let v = (iv as f32 + 0.5) / face as f32 * 2.0 - 1.0;
                    let c = self.lookup(direction(u, v));
                    let k = 3 * ((iu + face * col) + w * (iv + face * row));
                    data[k..k + 3].copy_from_slice(&c.to_array());
                }
            }
        }
        Ok(Pfm { width: w, height: h, data })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cross with face size `bs` where each face is filled with `colour(col, row)`.
    fn cross(bs: usize) -> Cubemap {
        let (w, h) = (3 * bs, 4 * bs);
        let mut data = Vec::with_capacity(w * h * 3);
        for row in 0..h {
            for x in 0..w {
                data.extend([(x / bs) as f32, (row / bs) as f32, 1.0]);
            }
        }
        Cubemap::new(Pfm { width: w, height: h, data }, 2.0).unwrap()
    }

    #[test]
    fn each_axis_finds_its_face() {
        let c = cross(4);
        let face = |d: Vec3| {
            let p = c.lookup(d);
            assert_eq!(p.b, 2.0, "scaleFactor applies");
            (p.r as u32 / 2, p.g as u32 / 2)
        };
        assert_eq!(face(Vec3::X), (2, 2));
        assert_eq!(face(-Vec3::X), (0, 2));
        assert_eq!(face(Vec3::Y), (1, 3));
        assert_eq!(face(-Vec3::Y), (1, 1));
        assert_eq!(face(Vec3::Z), (1, 0));
        assert_eq!(face(-Vec3::Z), (1, 2));
    }

    #[test]
    fn assignment_check_plus_z_lands_at_the_face_centre() {
        // Direction (0, 0, 1) must land at x = 1.5·bs, y = 0.5·bs (assignment text).
        let bs = 8;
        let (w, h) = (3 * bs, 4 * bs);
        let mut data = vec![0.0; w * h * 3];
        let k = 3 * ((bs / 2) * w + bs + bs / 2);
        data[k] = 7.0;
        let c = Cubemap::new(Pfm { width: w, height: h, data }, 1.0).unwrap();
        assert_eq!(c.lookup(Vec3::Z).r, 7.0);
    }

    #[test]
    fn edges_clamp_inside_the_face() {
        let c = cross(4);
        // Exactly on a cube edge (u = 1 on the +Y face): clamped to the face's last column.
        let p = c.lookup(Vec3::new(1.0, 1.0, 0.0));
        assert_eq!((p.r as u32 / 2, p.g as u32 / 2), (1, 3));
        assert!(Cubemap::new(Pfm { width: 6, height: 6, data: vec![0.0; 108] }, 1.0).is_err());
    }

    /// An equirect map whose every pixel holds the direction through its centre.
    fn direction_map(w: u32, h: u32) -> Equirect {
        use std::f32::consts::PI;
        let mut image = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let (phi, theta) = (u * 2.0 * PI - PI, v * PI);
                let d = Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos());
                image.pixels[(y * w + x) as usize] = Rgb::from_array(d.to_array());
            }
        }
        Equirect { image, filter: Filter::Bilinear }
    }

    #[test]
    fn converted_cross_looks_the_same_way() {
        // Convert, then look directions up in the cross: each must find (nearly) itself.
        let cross = Cubemap::new(direction_map(512, 256).to_cross(64).unwrap(), 1.0).unwrap();
        let mut worst: f32 = 0.0;
        for i in 0..2000 {
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / 2000.0;
            let phi = i as f32 * 2.399_963; // golden-angle spiral over the sphere
            let r = (1.0 - z * z).sqrt();
            let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let found = Vec3::from_array(cross.lookup(d).to_array()).normalize();
            worst = worst.max(found.angle_between(d));
        }
        // A face pixel spans 2/64 in face coordinates: at most ~1.8° diagonally; the
        // equirect's own pixels add ~0.5°.
        assert!(worst.to_degrees() < 2.5, "worst angle {}°", worst.to_degrees());
    }

    #[test]
    fn equirect_orientation() {
        let m = direction_map(64, 32);
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            let c = Vec3::from_array(m.lookup(d).to_array());
            assert!(c.normalize().dot(d) > 0.99, "{d} → {c}");
        }
    }

    #[test]
    fn the_filter_is_chosen_per_map() {
        // A 4×2 map: pixel (i, j) holds i + 10j; +x is at u = 0.75, v = 0.5: x = 2.5, y = 0.5.
        let mut image = Image::new(4, 2);
        for (k, p) in image.pixels.iter_mut().enumerate() {
            *p = Rgb::splat((k % 4) as f32 + 10.0 * (k / 4) as f32);
        }
        let mut map = Equirect { image, filter: Filter::Bilinear };
        assert!((map.lookup(Vec3::X).r - (2.5 + 5.0)).abs() < 1e-4, "the mean of (2, 3) × rows 0, 1");
        map.filter = Filter::Nearest;
        assert_eq!(map.lookup(Vec3::X).r, 13.0, "floor(2.5 + ½) = 3, floor(0.5 + ½) = 1");
        // Bilinear on the cross blends within a face and never reaches the next one.
        let mut c = cross(4);
        c.filter = Filter::Bilinear;
        let p = c.lookup(Vec3::new(1.0, 1.0, 1e-3));
        assert_eq!((p.r as u32 / 2, p.g as u32 / 2), (1, 3));
    }
}
