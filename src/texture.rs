//! Image textures: they replace a shader's diffuse colour (docs/scene-format.md §9).
//!
//! ```xml
//! <texture type="RepeatTexture"><image>bricks.png</image></texture>   <!-- or ClampTexture -->
//! <texture type="RepeatTexture"><image>bricks.png</image><filter>bilinear</filter></texture>
//! ```
//! 8-bit values / 255 are used as linear colour, as the original framework did. Texel
//! `(i, j)` sits at `x = u·W = i`, `y = (1 − v)·H = j`. The default lookup is nearest,
//! `(floor(x + ½), floor(y + ½))` (docs/scene-format.md §9); `<filter>bilinear</filter>` (ray2's
//! extension) blends the four texels around `(x, y)` instead (see [`bilinear`]). Indices
//! wrap (Repeat) or clamp (Clamp) to the image.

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

/// How a lookup between texel centres is answered (`<filter>nearest|bilinear</filter>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Bilinear,
}

impl Filter {
    /// The filter named in a scene (case-insensitive).
    pub fn from_name(name: &str) -> Option<Filter> {
        match name.to_ascii_lowercase().as_str() {
            "nearest" => Some(Filter::Nearest),
            "bilinear" => Some(Filter::Bilinear),
            _ => None,
        }
    }

    /// The value at continuous texel coordinates `(x, y)` (texel centres at whole
    /// numbers); `texel` resolves indices outside the image (wrapping or clamping).
    pub fn apply(self, x: f32, y: f32, texel: impl Fn(i64, i64) -> Rgb) -> Rgb {
        match self {
            Filter::Nearest => texel(whole((x + 0.5).floor()), whole((y + 0.5).floor())),
            Filter::Bilinear => bilinear(x, y, texel),
        }
    }
}

/// Texel indices stay within ±2⁴⁰, so that `i + 1` cannot overflow; an f32 that large
/// has no fractional part left, so no lookup there means anything finer anyway.
const MAX_TEXEL_INDEX: f32 = (1u64 << 40) as f32;

/// A whole texel index from a floored coordinate, clamped to ±[`MAX_TEXEL_INDEX`]
/// (0 for NaN or ±∞).
fn whole(t: f32) -> i64 {
    if t.is_finite() {
        t.clamp(-MAX_TEXEL_INDEX, MAX_TEXEL_INDEX) as i64
    } else {
        0
    }
}

/// Bilinear interpolation at `(x, y)`: with `i = floor(x)`, `j = floor(y)`,
/// `fx = x − i`, `fy = y − j`, the texels `(i, j)`, `(i+1, j)`, `(i, j+1)`, `(i+1, j+1)`
/// weighted `(1−fx)(1−fy)`, `fx(1−fy)`, `(1−fx)fy`, `fx·fy`.
pub fn bilinear(x: f32, y: f32, texel: impl Fn(i64, i64) -> Rgb) -> Rgb {
    let (x, y) = (if x.is_finite() { x } else { 0.0 }, if y.is_finite() { y } else { 0.0 });
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (i, j) = (whole(x0), whole(y0));
    let top = texel(i, j) * (1.0 - fx) + texel(i + 1, j) * fx;
    let bottom = texel(i, j + 1) * (1.0 - fx) + texel(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// 8-bit RGB, top row first (a quarter of the memory of f32 texels; each lookup
    /// divides by 255).
    pub texels: Vec<[u8; 3]>,
    pub wrap: Wrap,
    pub filter: Filter,
}

impl Texture {
    /// Loads a PNG texture.
    pub fn load(path: &Path, wrap: Wrap, filter: Filter) -> Result<Texture, ImageError> {
        let (width, height, rgb) = read_png_rgb8(path)?;
        let texels = rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        Ok(Texture { width, height, texels, wrap, filter })
    }

    /// The texture's value at `uv`, by its filter.
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        let (x, y) = (uv.x * self.width as f32, (1.0 - uv.y) * self.height as f32);
        self.filter.apply(x, y, |i, j| self.texel(i, j))
    }

    /// Texel `(i, j)`, wrapped or clamped into the image.
    fn texel(&self, i: i64, j: i64) -> Rgb {
        let fit = |i: i64, size: u32| match self.wrap {
            Wrap::Repeat => i.rem_euclid(i64::from(size)) as usize,
            Wrap::Clamp => i.clamp(0, i64::from(size) - 1) as usize,
        };
        let [r, g, b] = self.texels[fit(j, self.height) * self.width as usize + fit(i, self.width)];
        Rgb::new(r.into(), g.into(), b.into()) * (1.0 / 255.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2×2: red, green on top; blue, white below.
    fn quad(wrap: Wrap) -> Texture {
        quad_filtered(wrap, Filter::Nearest)
    }

    fn quad_filtered(wrap: Wrap, filter: Filter) -> Texture {
        Texture {
            width: 2,
            height: 2,
            texels: vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]],
            wrap,
            filter,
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

    #[test]
    fn bilinear_blends_the_four_texels_around() {
        let t = quad_filtered(Wrap::Clamp, Filter::Bilinear);
        // At a texel centre: that texel. (0.5, 0.5) → x = 1, y = 1: white.
        assert_eq!(t.lookup(Vec2::new(0.5, 0.5)), Rgb::WHITE);
        // u = 0.25 → x = 0.5, v = 0.75 → y = 0.5: the mean of all four.
        assert_eq!(t.lookup(Vec2::new(0.25, 0.75)), Rgb::new(0.5, 0.5, 0.5));
        // u = 0.125 → x = 0.25 (fx = ¼), v = 1 → y = 0 (top row): ¾ red + ¼ green.
        assert_eq!(t.lookup(Vec2::new(0.125, 1.0)), Rgb::new(0.75, 0.25, 0.0));
        // Clamped beyond the right edge: x = 1.5 blends column 1 with itself.
        assert_eq!(t.lookup(Vec2::new(0.75, 1.0)), Rgb::new(0.0, 1.0, 0.0));
        // Repeat wraps the blend around: x = 1.5 → ½ green + ½ red.
        let r = quad_filtered(Wrap::Repeat, Filter::Bilinear);
        assert_eq!(r.lookup(Vec2::new(0.75, 1.0)), Rgb::new(0.5, 0.5, 0.0));
        assert!(r.lookup(Vec2::new(f32::NAN, 0.3)).is_finite());
    }

    #[test]
    fn extreme_finite_coordinates_stay_in_the_image() {
        // `vt 1e30`: the index saturated to i64::MAX and `i + 1` overflowed.
        for wrap in [Wrap::Repeat, Wrap::Clamp] {
            for filter in [Filter::Nearest, Filter::Bilinear] {
                let t = quad_filtered(wrap, filter);
                for uv in [Vec2::new(1e30, -1e30), Vec2::new(-3e38, 3e38), Vec2::new(f32::MAX, 0.5)] {
                    assert!(t.lookup(uv).is_finite(), "{wrap:?} {filter:?} {uv}");
                }
            }
        }
    }
}
