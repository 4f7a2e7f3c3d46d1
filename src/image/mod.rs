//! Images: linear `f32` RGB in memory; gamma is applied only when writing 8-bit files.
//!
//! Output formats by extension: `.png` (8-bit, 2.2 gamma), `.exr` (linear 32-bit float
//! RGB, via the exr crate) and `.pfm` (linear float). Output goes to a
//! temporary file beside the target that is renamed over it once complete, so an error
//! never leaves a half-written file behind.

mod exr;
mod pfm;
mod png;

pub use self::png::{read_png_rgb8, write_png};
pub use pfm::{parse_pfm, read_pfm, write_pfm, Pfm};

use crate::math::Rgb;
use std::fs::File;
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
    #[error("{}: unknown output format \"{ext}\" (expected .png, .exr or .pfm)", path.display())]
    UnknownFormat { path: PathBuf, ext: String },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

impl ImageError {
    pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> ImageError {
        ImageError::Io { path: path.to_path_buf(), message: e.to_string() }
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
        Image { width, height, pixels: vec![Rgb::BLACK; width as usize * height as usize] }
    }

    /// 8-bit RGB bytes, top row first.
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.pixels.iter().flat_map(|p| p.to_array().map(encode_8bit)).collect()
    }

    /// Writes the image in the format its extension names (`.png`, `.exr`, `.pfm`).
    pub fn save(&self, path: &Path) -> Result<(), ImageError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "png" => write_atomically(path, |f| write_png(f, self.width, self.height, &self.to_rgb8())),
            "exr" => write_atomically(path, |f| exr::write_exr(f, self)),
            "pfm" => write_atomically(path, |f| write_pfm(f, self)),
            _ => Err(ImageError::UnknownFormat { path: path.to_path_buf(), ext }),
        }
    }
}

/// Reads a linear float image by extension: `.hdr` (Radiance RGBE), `.exr` or `.pfm`.
pub fn read_float_image(path: &Path) -> Result<Image, ImageError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    crate::input::check_file(path).map_err(|m| ImageError::io(path, m))?;
    match ext.as_str() {
        "hdr" => {
            let file = std::fs::File::open(path).map_err(|e| ImageError::io(path, e))?;
            let loader =
                radiant::Loader::new(std::io::BufReader::new(file)).map_err(|e| ImageError::io(path, e))?;
            if (loader.width as u64) * (loader.height as u64) > pfm::MAX_PFM_PIXELS {
                let message = format!(
                    "{}×{} pixels is more than the {} accepted",
                    loader.width,
                    loader.height,
                    pfm::MAX_PFM_PIXELS
                );
                return Err(ImageError::io(path, message));
            }
            let hdr = loader.load_image().map_err(|e| ImageError::io(path, e))?;
            let pixels = hdr.data.iter().map(|p| Rgb::new(p.r, p.g, p.b)).collect();
            Ok(Image { width: hdr.width as u32, height: hdr.height as u32, pixels })
        }
        "exr" => exr::read_exr(path).map_err(|e| ImageError::io(path, e)),
        "pfm" => Ok(read_pfm(path)?.to_image()),
        _ => {
            Err(ImageError::io(path, format!("unknown image format \"{ext}\" (expected .hdr, .exr or .pfm)")))
        }
    }
}

/// Runs `write` on a temporary file in `path`'s folder, then renames it to `path`; on
/// error the temporary file is removed.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), ImageError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(ImageError::io(path, "the output folder does not exist"));
    }
    let tmp =
        tempfile::Builder::new().prefix(".ray2-").tempfile_in(dir).map_err(|e| ImageError::io(path, e))?;
    let mut tmp = tmp;
    write(tmp.as_file_mut()).map_err(|e| ImageError::io(path, e))?;
    // The temporary file is created private (0600); the result is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let readable = std::fs::Permissions::from_mode(0o644);
        tmp.as_file().set_permissions(readable).map_err(|e| ImageError::io(path, e))?;
    }
    tmp.persist(path).map_err(|e| ImageError::io(path, e.error))?;
    Ok(())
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
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(std::fs::metadata(&path).unwrap().permissions().mode() & 0o777, 0o644);
        }
    }

    #[test]
    fn exr_and_pfm_round_trip_linear_values() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = Image::new(3, 2);
        for (k, p) in img.pixels.iter_mut().enumerate() {
            *p = Rgb::new(k as f32 * 0.25, 100.0 + k as f32, 1e-3);
        }
        let pfm = dir.path().join("x.pfm");
        img.save(&pfm).unwrap();
        assert_eq!(pfm::read_pfm(&pfm).unwrap().to_image(), img);
        let exr = dir.path().join("x.exr");
        img.save(&exr).unwrap();
        assert_eq!(exr::read_exr(&exr).unwrap(), img);
        assert_eq!(read_float_image(&exr).unwrap(), img);
        assert_eq!(read_float_image(&pfm).unwrap(), img);
    }

    #[test]
    fn unknown_extension_and_missing_folder_are_errors() {
        let img = Image::new(1, 1);
        let e = img.save(Path::new("out.jpg")).unwrap_err();
        assert!(e.to_string().contains("unknown output format \"jpg\""), "{e}");
        let e = img.save(Path::new("/no/such/folder/out.png")).unwrap_err();
        assert!(e.to_string().contains("folder does not exist"), "{e}");
    }
}
