//! OpenEXR files: output in linear 32-bit float RGB, exposure applied, no gamma
//! (docs/scene-format.md §7); input of the first RGB(A) layer (environment maps).

use super::Image;
use exr::prelude::*;
use std::fs::File;

/// Writes `img` as a single-layer RGB EXR (ZIP compressed) into `file`.
pub fn write_exr(file: &mut File, img: &Image) -> std::result::Result<(), String> {
    let w = img.width as usize;
    let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
        let p = img.pixels[y * w + x];
        (p.r, p.g, p.b)
    });
    let layer = Layer::new(
        (w, img.height as usize),
        LayerAttributes::named("rgb"),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    exr::image::Image::from_layer(layer)
        .write()
        .to_buffered(std::io::BufWriter::new(file))
        .map_err(|e| e.to_string())
}

/// Parses the first RGB(A) layer of an EXR file (alpha is dropped; see `read_layer`) as
/// the image its **display window** shows: the data window's pixels where it lies, black
/// (zero) elsewhere, as OpenEXR defines it (a 1×1 data window in a 64×32 image is one
/// pixel of a 64×32 map, not a uniform 1×1 map).
pub fn parse_exr(bytes: &[u8]) -> std::result::Result<Image, String> {
    let (data, file, layer) = read_layer(bytes)?;
    let display = file.display_window;
    let at = layer.layer_position;
    if at == display.position
        && (data.width as usize, data.height as usize) == (display.size.0, display.size.1)
    {
        return Ok(data);
    }
    let (w, h) = (display.size.0 as u64, display.size.1 as u64);
    super::check_size(w, h).map_err(|e| format!("the display window: {e}"))?;
    super::check_expansion(bytes.len(), w * h * 12)?;
    let mut image = Image::try_new(w as u32, h as u32)?;
    // The data window's pixel (x, y) is the display window's (x + dx, y + dy).
    let (dx, dy) =
        (i64::from(at.0) - i64::from(display.position.0), i64::from(at.1) - i64::from(display.position.1));
    for y in 0..i64::from(data.height) {
        for x in 0..i64::from(data.width) {
            let (tx, ty) = (x + dx, y + dy);
            if (0..w as i64).contains(&tx) && (0..h as i64).contains(&ty) {
                image.pixels[(ty as u64 * w + tx as u64) as usize] =
                    data.pixels[(y as u64 * u64::from(data.width) + x as u64) as usize];
            }
        }
    }
    Ok(image)
}

/// The first RGB(A) layer of an EXR file with the file's and the layer's attributes. The
/// header is read first: a layer larger than [`super::MAX_PIXELS`], or than the file can
/// decode to, is refused before any pixel is allocated (a 20 KB file may claim
/// 40000×40000), and the image is allocated fallibly.
pub(super) fn read_layer(
    bytes: &[u8],
) -> std::result::Result<(Image, ImageAttributes, LayerAttributes), String> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| e.to_string())?;
    for header in meta.headers.iter() {
        let size = header.layer_size;
        super::check_size(size.0 as u64, size.1 as u64)?;
        let sample_bytes: u64 =
            header.channels.list.iter().map(|c| c.sample_type.bytes_per_sample() as u64).sum();
        super::check_expansion(bytes.len(), size.0 as u64 * size.1 as u64 * sample_bytes)?;
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| Image::try_new(size.0 as u32, size.1 as u32),
            |img: &mut std::result::Result<Image, String>,
             Vec2(x, y),
             (r, g, b, _a): (f32, f32, f32, f32)| {
                if let Ok(img) = img {
                    let w = img.width as usize;
                    img.pixels[y * w + x] = crate::math::Rgb::new(r, g, b);
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| e.to_string())?;
    Ok((image.layer_data.channel_data.pixels?, image.attributes, image.layer_data.attributes))
}
