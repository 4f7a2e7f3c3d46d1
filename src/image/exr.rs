//! OpenEXR files: output in linear 32-bit float RGB, exposure applied, no gamma (spec §7);
//! input of the first RGB(A) layer (environment maps).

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

/// Reads the first RGB(A) layer of an EXR file (alpha is dropped).
pub fn read_exr(path: &std::path::Path) -> std::result::Result<Image, String> {
    let image = read_first_rgba_layer_from_file(
        path,
        |size, _| Image::new(size.0 as u32, size.1 as u32),
        |img: &mut Image, Vec2(x, y), (r, g, b, _a): (f32, f32, f32, f32)| {
            let w = img.width as usize;
            img.pixels[y * w + x] = crate::math::Rgb::new(r, g, b);
        },
    )
    .map_err(|e| e.to_string())?;
    Ok(image.layer_data.channel_data.pixels)
}
