//! The cubemap environment: the colour of rays that miss everything (spec §8).
//!
//! ```xml
//! <cubemap><filename>kitchen.pfm</filename><scaleFactor>2</scaleFactor></cubemap>
//! ```
//! The PFM holds a vertical cross 3 faces wide and 4 tall (face size `bs = width/3`).
//! Counting rows from the first row stored in the file (PFM stores bottom-up), the faces
//! sit at (column, row): +X (2,2), −X (0,2), +Y (1,3), −Y (1,1), +Z (1,0), −Z (1,2).
//! Seen top-down this is the usual cross: +Y on top; −X, −Z, +X; −Y; +Z upside down.

use crate::image::Pfm;
use crate::math::{Rgb, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct Cubemap {
    pfm: Pfm,
    face: usize,
    scale: f32,
}

impl Cubemap {
    /// A cubemap from a 3×4 cross; `scale` multiplies every lookup.
    pub fn new(pfm: Pfm, scale: f32) -> Result<Cubemap, String> {
        let face = pfm.width / 3;
        if face == 0 || pfm.width != 3 * face || pfm.height != 4 * face {
            return Err(format!(
                "a cubemap must be a 3×4 cross (width = 3·face, height = 4·face), found {}×{}",
                pfm.width, pfm.height
            ));
        }
        Ok(Cubemap { pfm, face, scale })
    }

    /// Nearest lookup in direction `d` (spec §8): pick the dominant axis, project to the
    /// face (`u`, `v` in [−1, 1]), `iu = floor(bs(u + 1)/2)`, `iv = floor(bs(v + 1)/2)`,
    /// clamped to the face (the original bled into neighbouring faces at the edges).
    pub fn lookup(&self, d: Vec3) -> Rgb {
        let a = d.abs();
        let (u, v, col, row) = if a.x > a.y && a.x > a.z {
            let (col, row) = if d.x > 0.0 { (2, 2) } else { (0, 2) };
            (d.z / d.x, d.y / a.x, col, row)
        } else if a.y > a.z {
            let (col, row) = if d.y > 0.0 { (1, 3) } else { (1, 1) };
            (d.x / a.y, d.z / d.y, col, row)
        } else {
            let (col, row) = if d.z > 0.0 { (1, 0) } else { (1, 2) };
            (d.x / a.z, -d.y / d.z, col, row)
        };
        let bs = self.face as f32;
        let index = |t: f32| -> usize {
            let i = (bs * (t + 1.0) / 2.0).floor();
            if i.is_finite() {
                (i.max(0.0) as usize).min(self.face - 1)
            } else {
                0
            }
        };
        let (iu, iv) = (index(u), index(v));
        self.pfm.get(iu + self.face * col, iv + self.face * row) * self.scale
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
}
