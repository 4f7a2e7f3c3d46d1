//! Image textures: they replace a shader's diffuse colour (spec §10).
//!
//! ```xml
//! <texture type="RepeatTexture"><image>bricks.png</image></texture>   <!-- or ClampTexture -->
//! ```
//! 8-bit values / 255 are used as linear colour, as the original framework did. The
//! lookup is nearest: `x = floor(u·W + ½)`, `y = floor((1 − v)·H + ½)`, wrapped
//! (Repeat) or clamped (Clamp) to the image.

use crate::image::{read_png_rgb8, ImageError};
use crate::math::{Rgb, Vec2};
use std::path::Path;

/// Index of a texture in [`crate::scene::Scene::textures`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureId(pub u32);

/// What happens outside `[0, 1]²`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    Clamp,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// Top row first.
    pub texels: Vec<Rgb>,
    pub wrap: Wrap,
}

impl Texture {
    /// Loads a PNG texture.
    pub fn load(path: &Path, wrap: Wrap) -> Result<Texture, ImageError> {
        let (width, height, rgb) = read_png_rgb8(path)?;
        let texels = rgb
            .chunks_exact(3)
            .map(|p| Rgb::new(p[0] as f32, p[1] as f32, p[2] as f32) * (1.0 / 255.0))
            .collect();
        Ok(Texture { width, height, texels, wrap })
    }

    /// The texel nearest to `uv`.
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        let fit = |t: f32, size: u32| -> usize {
            let i = (t * size as f32 + 0.5).floor();
            let i = if i.is_finite() { i as i64 } else { 0 };
            match self.wrap {
                Wrap::Repeat => i.rem_euclid(i64::from(size)) as usize,
                Wrap::Clamp => i.clamp(0, i64::from(size) - 1) as usize,
            }
        };
        let x = fit(uv.x, self.width);
        let y = fit(1.0 - uv.y, self.height);
        self.texels[y * self.width as usize + x]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2×2: red, green on top; blue, white below.
    fn quad(wrap: Wrap) -> Texture {
        Texture {
            width: 2,
            height: 2,
            texels: vec![
                Rgb::new(1.0, 0.0, 0.0),
                Rgb::new(0.0, 1.0, 0.0),
                Rgb::new(0.0, 0.0, 1.0),
                Rgb::WHITE,
            ],
            wrap,
        }
    }

    #[test]
    fn nearest_lookup_with_v_up() {
        let t = quad(Wrap::Repeat);
        // u = 0.3 → x = floor(1.1) = 1; v = 0.8 → y = floor(0.9) = 0 (top row).
        assert_eq!(t.lookup(Vec2::new(0.3, 0.8)), Rgb::new(0.0, 1.0, 0.0));
        // v = 0.2 → y = floor(2.1) = 2 → wraps to row 0 under Repeat.
        assert_eq!(t.lookup(Vec2::new(0.1, 0.2)), Rgb::new(1.0, 0.0, 0.0));
        // u = −0.7 ≡ 0.3: x = floor(−0.9) = −1 → 1.
        assert_eq!(t.lookup(Vec2::new(-0.7, 0.8)), Rgb::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn clamp_stays_on_the_edge() {
        let t = quad(Wrap::Clamp);
        assert_eq!(t.lookup(Vec2::new(0.1, 0.2)), Rgb::new(0.0, 0.0, 1.0));
        assert_eq!(t.lookup(Vec2::new(5.0, -3.0)), Rgb::WHITE);
        assert_eq!(t.lookup(Vec2::new(f32::NAN, 0.9)), Rgb::new(1.0, 0.0, 0.0));
    }
}
