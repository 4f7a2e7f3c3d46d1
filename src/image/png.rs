//! 8-bit PNG files.

use super::ImageError;
use std::io::Write;
use std::path::Path;

/// The largest PNG read: 2^28 pixels (checked before the pixels are allocated).
pub const MAX_PNG_PIXELS: u64 = 1 << 28;

/// Writes 8-bit RGB rows (top first) as PNG.
pub fn write_png(w: impl Write, width: u32, height: u32, rgb: &[u8]) -> Result<(), String> {
    let mut enc = png::Encoder::new(std::io::BufWriter::new(w), width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

/// Reads a PNG as 8-bit RGB (palette, grey, 16-bit and alpha are converted): returns
/// `(width, height, bytes)`, top row first.
pub fn read_png_rgb8(path: &Path) -> Result<(u32, u32, Vec<u8>), ImageError> {
    let bytes = crate::input::read(path).map_err(|e| ImageError::io(path, e))?;
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(|e| ImageError::io(path, e))?;
    let (w, h) = reader.info().size();
    if u64::from(w) * u64::from(h) > MAX_PNG_PIXELS {
        let message = format!("{w}×{h} pixels is more than the {MAX_PNG_PIXELS} accepted");
        return Err(ImageError::io(path, message));
    }
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| ImageError::io(path, e))?;
    let channels = info.color_type.samples();
    let rgb = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .flat_map(|p| match channels {
            1 | 2 => [p[0], p[0], p[0]],
            _ => [p[0], p[1], p[2]],
        })
        .collect();
    Ok((info.width, info.height, rgb))
}
