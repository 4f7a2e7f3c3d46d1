//! Image parts: the pixels of a region of a render, as an OpenEXR file in 32-bit float
//! whose **data window** is the region and whose **display window** is the whole image,
//! with what a merge must check in the header:
//!
//! | attribute | type | value |
//! |---|---|---|
//! | `ray2.scene` | string | SHA-256 of the scene (its XML and every file it reads) |
//! | `ray2.samples` | int | samples per pixel along each axis |
//! | `ray2.version` | string | `ray2 --version` |
//! | `ray2.tile`, `ray2.tiles` | int | the tile index and count (−1 for a `--crop`) |

use super::{Image, ImageError};
use crate::region::Region;
use exr::meta::attribute::{AttributeValue, IntegerBounds, Text};
use exr::prelude::{Encoding, Layer, LayerAttributes, SpecificChannels, Vec2, WritableImage};
use std::path::Path;

/// What identifies the render a part belongs to, and which part it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    /// SHA-256 of the scene, in hex.
    pub scene: String,
    pub samples: u32,
    pub version: String,
    /// `(index, count)` for a `--tile`, `None` for a `--crop`.
    pub tile: Option<(u32, u32)>,
    /// The whole image's size (the display window).
    pub width: u32,
    pub height: u32,
}

/// A part read back: its header and its pixels, placed at `window`.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub info: PartInfo,
    pub window: Region,
    pub image: Image,
}

const SCENE: &str = "ray2.scene";
const SAMPLES: &str = "ray2.samples";
const VERSION: &str = "ray2.version";
const TILE: &str = "ray2.tile";
const TILES: &str = "ray2.tiles";

/// Writes `image`, the pixels of `window`, as a part file (atomically, as every output).
pub fn write_part(path: &Path, image: &Image, window: Region, info: &PartInfo) -> Result<(), ImageError> {
    let text = |s: &str| {
        Text::new_or_none(s).ok_or_else(|| ImageError::io(path, format!("\"{s}\" is not an EXR string")))
    };
    let (scene, version) = (text(&info.scene)?, text(&info.version)?);
    super::write_atomically(path, |file| {
        let w = image.width as usize;
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = image.pixels[y * w + x];
            (p.r, p.g, p.b)
        });
        let mut attributes = LayerAttributes::named("rgb");
        attributes.layer_position = Vec2(window.x0 as i32, window.y0 as i32);
        let (index, count) = info.tile.map_or((-1, -1), |(i, n)| (i as i32, n as i32));
        for (name, value) in [
            (SCENE, AttributeValue::Text(scene)),
            (SAMPLES, AttributeValue::I32(info.samples as i32)),
            (VERSION, AttributeValue::Text(version)),
            (TILE, AttributeValue::I32(index)),
            (TILES, AttributeValue::I32(count)),
        ] {
            attributes.other.insert(Text::from(name), value);
        }
        let layer = Layer::new((w, image.height as usize), attributes, Encoding::SMALL_LOSSLESS, channels);
        let mut exr_image = exr::image::Image::from_layer(layer);
        exr_image.attributes.display_window =
            IntegerBounds::new((0, 0), (info.width as usize, info.height as usize));
        exr_image.write().to_buffered(std::io::BufWriter::new(file)).map_err(|e| e.to_string())
    })
}

/// Reads a part file written by [`write_part`]; a file without ray2's attributes, or with
/// a data window outside its display window, is an error.
pub fn read_part(path: &Path) -> Result<Part, ImageError> {
    let bytes = crate::input::read(path).map_err(|m| ImageError::io(path, m))?;
    parse_part(&bytes).map_err(|m| ImageError::io(path, m))
}

fn parse_part(bytes: &[u8]) -> Result<Part, String> {
    let (pixels, file, layer) = super::exr::read_layer(bytes)?;
    let missing = |name: &str| format!("not a ray2 part (no {name} attribute)");
    let text = |name: &str| match layer.other.get(&Text::from(name)) {
        Some(AttributeValue::Text(t)) => Ok(t.to_string()),
        _ => Err(missing(name)),
    };
    let int = |name: &str| match layer.other.get(&Text::from(name)) {
        Some(AttributeValue::I32(v)) => Ok(*v),
        _ => Err(missing(name)),
    };
    let display = file.display_window;
    let (width, height) = (display.size.0 as u32, display.size.1 as u32);
    let position = layer.layer_position;
    let inside = display.position == Vec2(0, 0) && position.0 >= 0 && position.1 >= 0;
    let (x0, y0) = (position.0 as u32, position.1 as u32);
    let window = Region { x0, x1: x0 + pixels.width, y0, y1: y0 + pixels.height };
    if !inside || window.x1 > width || window.y1 > height {
        return Err(format!("the data window {window:?} is not inside the {width}×{height} display window"));
    }
    let tile = match (int(TILE)?, int(TILES)?) {
        (-1, -1) => None,
        (i, n) if 0 <= i && i < n && n as u32 <= height => Some((i as u32, n as u32)),
        (i, n) => return Err(format!("bad tile attributes {i}/{n}")),
    };
    let samples = u32::try_from(int(SAMPLES)?).map_err(|_| "bad ray2.samples".to_string())?;
    let info = PartInfo { scene: text(SCENE)?, samples, version: text(VERSION)?, tile, width, height };
    Ok(Part { info, window, image: pixels })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rgb;

    #[test]
    fn a_part_round_trips_with_its_window_and_header() {
        let dir = tempfile::tempdir().unwrap();
        let mut image = Image::new(3, 2);
        for (k, p) in image.pixels.iter_mut().enumerate() {
            *p = Rgb::new(k as f32 + 0.125, -1.5, 1e-7 * k as f32);
        }
        let window = Region { x0: 4, x1: 7, y0: 5, y1: 7 };
        let info = PartInfo {
            scene: "ab12".into(),
            samples: 3,
            version: "0.1.0 (test)".into(),
            tile: Some((2, 9)),
            width: 10,
            height: 12,
        };
        let path = dir.path().join("p.exr");
        write_part(&path, &image, window, &info).unwrap();
        let part = read_part(&path).unwrap();
        assert_eq!(part, Part { info: info.clone(), window, image: image.clone() });
        // More tiles than rows cannot come from `--tile`.
        write_part(&path, &image, window, &PartInfo { tile: Some((2, 13)), ..info }).unwrap();
        assert!(read_part(&path).unwrap_err().to_string().contains("bad tile attributes 2/13"));
        // A plain EXR is not a part.
        image.save(&dir.path().join("plain.exr")).unwrap();
        let e = read_part(&dir.path().join("plain.exr")).unwrap_err().to_string();
        assert!(e.contains("not a ray2 part (no ray2.tile attribute)"), "{e}");
    }
}
