//! Images: linear `f32` RGB in memory; gamma is applied only when writing 8-bit files.
//!
//! Output goes to a temporary file beside the target that is renamed over it once
//! complete, so an error never leaves a half-written file behind.

use crate::math::Rgb;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A linear RGB image, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Rgb>,
}

/// Why an image could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{}: unknown output format \"{ext}\" (expected .png)", path.display())]
    UnknownFormat { path: PathBuf, ext: String },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

impl ImageError {
    fn io(path: &Path, e: impl std::fmt::Display) -> ImageError {
        ImageError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}

/// The 8-bit code of a linear value: `floor(clamp(c^(1/2.2), 0, 1)·255 + 0.5)` — pure 2.2
/// gamma as the original framework wrote, not the sRGB curve.
pub fn encode_8bit(c: f32) -> u8 {
    let v = c.max(0.0).powf(1.0 / 2.2).min(1.0);
    (v * 255.0 + 0.5).floor() as u8
}

impl Image {
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            pixels: vec![Rgb::BLACK; width as usize * height as usize],
        }
    }

    /// 8-bit RGB bytes, top row first.
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| p.to_array().map(encode_8bit))
            .collect()
    }

    /// Writes the image in the format its extension names (`.png`).
    pub fn save(&self, path: &Path) -> Result<(), ImageError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" => write_atomically(path, |w| {
                write_png(w, self.width, self.height, &self.to_rgb8())
            }),
            _ => Err(ImageError::UnknownFormat {
                path: path.to_path_buf(),
                ext,
            }),
        }
    }
}

/// Writes 8-bit RGB rows (top first) as PNG.
pub fn write_png(w: &mut dyn Write, width: u32, height: u32, rgb: &[u8]) -> Result<(), String> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

/// Runs `write` into a temporary file in `path`'s folder, then renames it to `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), String>,
) -> Result<(), ImageError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(ImageError::io(path, "the output folder does not exist"));
    }
    let tmp = tempfile::Builder::new()
        .prefix(".ray2-")
        .tempfile_in(dir)
        .map_err(|e| ImageError::io(path, e))?;
    let mut out = std::io::BufWriter::new(tmp);
    write(&mut out).map_err(|e| ImageError::io(path, e))?;
    let tmp = out
        .into_inner()
        .map_err(|e| ImageError::io(path, e.error()))?;
    tmp.persist(path)
        .map_err(|e| ImageError::io(path, e.error))?;
    Ok(())
}

/// Reads a PNG as 8-bit RGB (palette, grey, 16-bit and alpha are converted): returns
/// `(width, height, bytes)`, top row first.
pub fn read_png_rgb8(path: &Path) -> Result<(u32, u32, Vec<u8>), ImageError> {
    let file = std::fs::File::open(path).map_err(|e| ImageError::io(path, e))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(|e| ImageError::io(path, e))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| ImageError::io(path, e))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_encoding_matches_the_original() {
        assert_eq!(encode_8bit(0.0), 0);
        assert_eq!(encode_8bit(1.0), 255);
        assert_eq!(encode_8bit(7.0), 255);
        assert_eq!(encode_8bit(-1.0), 0);
        // 0.5^(1/2.2) = 0.72974 → 186.08 → 186.
        assert_eq!(encode_8bit(0.5), 186);
        assert_eq!(encode_8bit(f32::NAN), 0);
    }

    #[test]
    fn png_round_trip_and_no_leftovers() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = Image::new(2, 1);
        img.pixels[1] = Rgb::new(1.0, 0.5, 0.0);
        let path = dir.path().join("x.png");
        img.save(&path).unwrap();
        let (w, h, rgb) = read_png_rgb8(&path).unwrap();
        assert_eq!((w, h), (2, 1));
        assert_eq!(rgb, vec![0, 0, 0, 255, 186, 0]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn unknown_extension_and_missing_folder_are_errors() {
        let img = Image::new(1, 1);
        let e = img.save(Path::new("out.jpg")).unwrap_err();
        assert!(
            e.to_string().contains("unknown output format \"jpg\""),
            "{e}"
        );
        let e = img.save(Path::new("/no/such/folder/out.png")).unwrap_err();
        assert!(e.to_string().contains("folder does not exist"), "{e}");
    }
}
