//! 8-bit PNG files.

use super::ImageError;
use std::io::Write;
use std::path::Path;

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
    parse_png_rgb8(&bytes).map_err(|e| ImageError::io(path, e))
}

/// Parses PNG bytes as [`read_png_rgb8`] does. The size in the header is checked against
/// [`super::MAX_PIXELS`] before the decoder's buffer is allocated (fallibly), whatever
/// the bit depth or palette.
pub fn parse_png_rgb8(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let (w, h) = reader.info().size();
    super::check_size(w.into(), h.into())?;
    // The compressed stream decodes to the raw rows (before palette and depth expansion).
    super::check_expansion(bytes.len(), reader.info().raw_bytes() as u64)?;
    let mut buf = crate::memory::try_vec(reader.output_buffer_size(), 0, "the PNG's pixels")?;
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let channels = info.color_type.samples();
    let mut rgb =
        crate::memory::try_with_capacity(3 * info.width as usize * info.height as usize, "the PNG")?;
    rgb.extend(buf[..info.buffer_size()].chunks_exact(channels).flat_map(|p| match channels {
        1 | 2 => [p[0], p[0], p[0]],
        _ => [p[0], p[1], p[2]],
    }));
    Ok((info.width, info.height, rgb))
}
