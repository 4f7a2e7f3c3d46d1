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
//! | `ray2.crop` | string | a `--crop`'s `X0,X1,Y0,Y1` (crops only) |
//!
//! A part read back must hold the pixels its header names: a tile's data window is its
//! band of rows ([`Region::tile`]), a crop's is its recorded crop.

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
const CROP: &str = "ray2.crop";

/// `r` as `--crop` writes it: `X0,X1,Y0,Y1`.
fn crop_spec(r: &Region) -> String {
    format!("{},{},{},{}", r.x0, r.x1, r.y0, r.y1)
}

/// Writes `image`, the pixels of `window`, as a part file (atomically, as every output).
pub fn write_part(path: &Path, image: &Image, window: Region, info: &PartInfo) -> Result<(), ImageError> {
    let text = |s: &str| {
        Text::new_or_none(s).ok_or_else(|| ImageError::io(path, format!("\"{s}\" is not an EXR string")))
    };
    let (index, count) = info.tile.map_or((-1, -1), |(i, n)| (i as i32, n as i32));
    let mut attributes = vec![
        (SCENE, AttributeValue::Text(text(&info.scene)?)),
        (SAMPLES, AttributeValue::I32(info.samples as i32)),
        (VERSION, AttributeValue::Text(text(&info.version)?)),
        (TILE, AttributeValue::I32(index)),
        (TILES, AttributeValue::I32(count)),
    ];
    if info.tile.is_none() {
        attributes.push((CROP, AttributeValue::Text(text(&crop_spec(&window))?)));
    }
    let position = (window.x0 as i32, window.y0 as i32);
    write_layer(path, image, position, (info.width as usize, info.height as usize), attributes)
}

/// Writes `image` as an EXR whose data window starts at `position` in a display window of
/// `display` pixels, with `attributes` on its layer.
fn write_layer(
    path: &Path,
    image: &Image,
    position: (i32, i32),
    display: (usize, usize),
    attributes: Vec<(&str, AttributeValue)>,
) -> Result<(), ImageError> {
    super::write_atomically(path, |file| {
        let w = image.width as usize;
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = image.pixels[y * w + x];
            (p.r, p.g, p.b)
        });
        let mut layer_attributes = LayerAttributes::named("rgb");
        layer_attributes.layer_position = Vec2(position.0, position.1);
        for (name, value) in attributes {
            layer_attributes.other.insert(Text::from(name), value);
        }
        let layer =
            Layer::new((w, image.height as usize), layer_attributes, Encoding::SMALL_LOSSLESS, channels);
        let mut exr_image = exr::image::Image::from_layer(layer);
        exr_image.attributes.display_window = IntegerBounds::new((0, 0), display);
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
    let size = |v: usize| u32::try_from(v).ok();
    let (Some(width), Some(height)) = (size(display.size.0), size(display.size.1)) else {
        return Err(format!(
            "the display window of {}×{} pixels is too large",
            display.size.0, display.size.1
        ));
    };
    super::check_size(width.into(), height.into()).map_err(|e| format!("the display window: {e}"))?;
    let position = layer.layer_position;
    let (x0, y0) = (i64::from(position.0), i64::from(position.1));
    let (x1, y1) = (x0 + i64::from(pixels.width), y0 + i64::from(pixels.height));
    let inside = display.position == Vec2(0, 0) && x0 >= 0 && y0 >= 0;
    if !inside || x1 > i64::from(width) || y1 > i64::from(height) {
        return Err(format!(
            "the data window (x {x0}..{x1}, y {y0}..{y1}) is not inside the {width}×{height} display window \
             at ({}, {})",
            display.position.0, display.position.1
        ));
    }
    // Inside a display window of u32 sizes: every bound fits.
    let window = Region { x0: x0 as u32, x1: x1 as u32, y0: y0 as u32, y1: y1 as u32 };
    let tile = match (int(TILE)?, int(TILES)?) {
        (-1, -1) => None,
        (i, n) if 0 <= i && i < n && n as u32 <= height => Some((i as u32, n as u32)),
        (i, n) => return Err(format!("bad tile attributes {i}/{n}")),
    };
    let expected = match tile {
        Some((i, n)) => Region::tile(i, n, width, height)?,
        None => {
            let crop = text(CROP)?;
            Region::crop(&crop, width, height)
                .map_err(|_| format!("bad ray2.crop \"{}\"", crate::scene::echo(&crop)))?
        }
    };
    if window != expected {
        let what = match tile {
            Some((i, n)) => format!("tile {i} of {n}"),
            None => format!("crop {}", crop_spec(&expected)),
        };
        return Err(format!(
            "its pixels (x {}..{}, y {}..{}) are not those of its {what} (x {}..{}, y {}..{})",
            window.x0, window.x1, window.y0, window.y1, expected.x0, expected.x1, expected.y0, expected.y1
        ));
    }
    let samples = int(SAMPLES)?;
    let samples =
        u32::try_from(samples).ok().filter(|&n| n >= 1).ok_or(format!("bad ray2.samples {samples}"))?;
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
            tile: None,
            width: 10,
            height: 12,
        };
        let path = dir.path().join("p.exr");
        write_part(&path, &image, window, &info).unwrap();
        let part = read_part(&path).unwrap();
        assert_eq!(part, Part { info: info.clone(), window, image: image.clone() }, "a crop");
        let band = Region::tile(2, 9, 10, 12).unwrap();
        let tile = PartInfo { tile: Some((2, 9)), ..info.clone() };
        let rows = Image::new(10, band.height());
        write_part(&path, &rows, band, &tile).unwrap();
        assert_eq!(read_part(&path).unwrap(), Part { info: tile, window: band, image: rows }, "a tile");
        // More tiles than rows cannot come from `--tile`.
        write_part(&path, &image, window, &PartInfo { tile: Some((2, 13)), ..info }).unwrap();
        assert!(read_part(&path).unwrap_err().to_string().contains("bad tile attributes 2/13"));
        // A plain EXR is not a part.
        image.save(&dir.path().join("plain.exr")).unwrap();
        let e = read_part(&dir.path().join("plain.exr")).unwrap_err().to_string();
        assert!(e.contains("not a ray2 part (no ray2.tile attribute)"), "{e}");
    }

    /// The error reading back a part forged with these header values (an 8×7 image, tile
    /// attributes `tile`, `samples`, a crop attribute `crop`, pixels `w`×`h` at `at`).
    fn forged(at: (i32, i32), (w, h): (u32, u32), display: usize, tile: (i32, i32), samples: i32) -> String {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
        let mut attributes = vec![
            (SCENE, AttributeValue::Text(Text::from("ab"))),
            (SAMPLES, AttributeValue::I32(samples)),
            (VERSION, AttributeValue::Text(Text::from("v"))),
            (TILE, AttributeValue::I32(tile.0)),
            (TILES, AttributeValue::I32(tile.1)),
        ];
        if tile.0 < 0 {
            attributes.push((CROP, AttributeValue::Text(Text::from("1,3,2,4"))));
        }
        write_layer(&path, &Image::new(w, h), at, (display, 7), attributes).unwrap();
        match read_part(&path) {
            Ok(_) => "accepted".to_string(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_part_holds_the_pixels_its_header_names() {
        // Tile 2 of 3 of 7 rows is rows 4..7; tile 1 is rows 2..4.
        assert_eq!(forged((0, 4), (8, 3), 8, (2, 3), 1), "accepted");
        let e = forged((0, 2), (8, 2), 8, (2, 3), 1);
        assert!(
            e.ends_with("its pixels (x 0..8, y 2..4) are not those of its tile 2 of 3 (x 0..8, y 4..7)"),
            "{e}"
        );
        let e = forged((0, 0), (8, 7), 8, (0, 3), 1);
        assert!(e.contains("are not those of its tile 0 of 3"), "a whole image labelled tile 0: {e}");
        assert_eq!(forged((1, 2), (2, 2), 8, (-1, -1), 1), "accepted");
        let e = forged((1, 2), (2, 3), 8, (-1, -1), 1);
        assert!(e.contains("are not those of its crop 1,3,2,4"), "{e}");
        // Values as values: a negative origin, a huge display window, a count of samples.
        let e = forged((-4, 0), (2, 2), 8, (-1, -1), 1);
        assert!(e.contains("the data window (x -4..-2, y 0..2) is not inside the 8×7 display window"), "{e}");
        let e = forged((0, 0), (2, 2), 1 << 26, (-1, -1), 1);
        assert!(e.contains("the display window: 67108864×7 pixels is more than the"), "{e}");
        assert!(forged((0, 4), (8, 3), 8, (2, 3), 0).contains("bad ray2.samples 0"));
        assert!(forged((0, 0), (8, 1), 8, (0, 1 << 30), 1).contains("bad tile attributes 0/1073741824"));
    }
}
