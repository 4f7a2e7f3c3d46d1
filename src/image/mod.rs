//! Images: linear `f32` RGB in memory; gamma is applied only when writing 8-bit files.
//!
//! Output formats by extension: `.png` (8-bit, 2.2 gamma), `.exr` (linear 32-bit float
//! RGB, via the exr crate) and `.pfm` (linear float). Output goes to a
//! temporary file beside the target that is renamed over it once complete, so an error
//! never leaves a half-written file behind.

mod exr;
mod part;
mod pfm;
mod png;

pub use self::png::{parse_png_rgb8, read_png_rgb8, write_png};
pub use exr::parse_exr;
pub use part::{read_part, write_part, Part, PartInfo};
pub use pfm::{parse_pfm, read_pfm, write_pfm, Pfm};

use crate::math::Rgb;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The most pixels of any image ray2 reads or makes (output, textures, PFM, HDR and EXR
/// maps, converted crosses): 2²⁸, 16384×16384; checked from a file's header before its
/// pixels are read. As linear f32 RGB that is 3 GiB.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Fails unless a `width`×`height` image is within 1 … [`MAX_PIXELS`] pixels.
pub fn check_size(width: u64, height: u64) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("{width}×{height} pixels: an image needs at least one"));
    }
    match width.checked_mul(height) {
        Some(n) if n <= MAX_PIXELS => Ok(()),
        _ => Err(format!("{width}×{height} pixels is more than the {MAX_PIXELS} accepted")),
    }
}

/// How many times its own size a compressed image file may decode to: 2048, twice
/// deflate's own limit (about 1032:1; PNG and the ZIP, PXR24 and DWA codecs of EXR use
/// it, RLE and B44 stay far below). A small file whose header claims a size it cannot
/// hold (a "decompression bomb") is refused before its pixel buffer is allocated.
pub const MAX_EXPANSION: u64 = 2048;

/// Fails when `decoded` bytes of pixels could not come from `file_len` bytes of file.
pub fn check_expansion(file_len: usize, decoded: u64) -> Result<(), String> {
    if decoded > (file_len as u64).saturating_mul(MAX_EXPANSION) {
        return Err(format!(
            "{file_len} bytes cannot hold the {decoded} bytes of pixels its header claims (at most {MAX_EXPANSION}× expansion)"
        ));
    }
    Ok(())
}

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
    /// An output path that cannot be written to (bad input: exit 2).
    #[error("{}: {message}", path.display())]
    BadOutput { path: PathBuf, message: String },
    /// A file that could not be read or written (a read is bad input, a failed write an
    /// I/O failure: the CLI tells them apart by when they happen).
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
    /// A black image of a size the program chose (tests, small fixed maps).
    pub fn new(width: u32, height: u32) -> Image {
        Image { width, height, pixels: vec![Rgb::BLACK; width as usize * height as usize] }
    }

    /// A black image of a size an input chose: within [`MAX_PIXELS`] and allocated
    /// fallibly, so an absurd size is an error, never an abort.
    pub fn try_new(width: u32, height: u32) -> Result<Image, String> {
        check_size(width.into(), height.into())?;
        let pixels = crate::memory::try_vec(width as usize * height as usize, Rgb::BLACK, "the image")?;
        Ok(Image { width, height, pixels })
    }

    /// 8-bit RGB bytes, top row first (encoded in parallel: `powf` per channel is most of
    /// the cost of writing a PNG).
    pub fn to_rgb8(&self) -> Result<Vec<u8>, String> {
        use rayon::prelude::*;
        let mut rgb = crate::memory::try_vec(3 * self.pixels.len(), 0, "the 8-bit image")?;
        rgb.par_chunks_mut(3)
            .zip(&self.pixels)
            .for_each(|(out, p)| out.copy_from_slice(&p.to_array().map(encode_8bit)));
        Ok(rgb)
    }

    /// The relative RMSE against `reference` of the same size: the root mean square of
    /// the differences over every pixel and channel, over the reference's mean value
    /// (`√(Σ(a − r)²/3N) / (Σr/3N)`), the noise measure of renderer comparisons.
    pub fn relative_rmse(&self, reference: &Image) -> f64 {
        assert_eq!((self.width, self.height), (reference.width, reference.height), "images of one size");
        let (mut sq, mut sum) = (0.0f64, 0.0f64);
        for (a, r) in self.pixels.iter().zip(&reference.pixels) {
            for (x, y) in a.to_array().into_iter().zip(r.to_array()) {
                sq += f64::from(x - y).powi(2);
                sum += f64::from(y);
            }
        }
        let n = 3.0 * self.pixels.len() as f64;
        (sq / n).sqrt() / (sum / n)
    }

    /// Writes the image in the format its extension names (`.png`, `.exr`, `.pfm`).
    pub fn save(&self, path: &Path) -> Result<(), ImageError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "png" => write_atomically(path, |f| write_png(f, self.width, self.height, &self.to_rgb8()?)),
            "exr" => write_atomically(path, |f| exr::write_exr(f, self)),
            "pfm" => write_atomically(path, |f| write_pfm(f, self)),
            _ => Err(ImageError::UnknownFormat { path: path.to_path_buf(), ext }),
        }
    }
}

/// Whether ray2 can write an image to `path`: checked before a render (and its dry run),
/// so a wrong target costs nothing. Its extension names a format ray2 writes; its folder
/// exists and this process may create files in it; and what `path` names now, if anything,
/// is a regular file or a symlink (the atomic rename replaces either). A directory, a
/// device, a FIFO or a socket is refused, as `sed -i` refuses them, rather than replaced
/// by a regular file.
pub fn check_output(path: &Path) -> Result<(), ImageError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if !matches!(ext.as_str(), "png" | "exr" | "pfm") {
        return Err(ImageError::UnknownFormat { path: path.to_path_buf(), ext });
    }
    check_target(path)
}

/// [`check_output`]'s checks of the target, for any file ray2 writes (images, a BVH
/// file): the folder exists and takes files, and `path` is nothing yet, a regular file or
/// a symlink.
pub fn check_target(path: &Path) -> Result<(), ImageError> {
    let bad =
        |message: &str| Err(ImageError::BadOutput { path: path.to_path_buf(), message: message.into() });
    let dir = output_dir(path);
    if !dir.is_dir() {
        return bad("the output folder does not exist");
    }
    if let Ok(metadata) = std::fs::symlink_metadata(path) {
        use std::os::unix::fs::FileTypeExt;
        let t = metadata.file_type();
        if t.is_dir() {
            return bad("is a directory, expected a file to write");
        }
        if !(t.is_file() || t.is_symlink()) {
            let what = if t.is_fifo() {
                "a FIFO"
            } else if t.is_socket() {
                "a socket"
            } else {
                "a device"
            };
            return bad(&format!("is {what}, not a regular file: ray2 replaces only regular files"));
        }
    }
    use nix::unistd::{access, AccessFlags};
    if access(dir, AccessFlags::W_OK | AccessFlags::X_OK).is_err() {
        return bad(&format!("cannot create files in the output folder {}", dir.display()));
    }
    Ok(())
}

/// Reads a linear float image by extension: `.hdr` (Radiance RGBE), `.exr` or `.pfm`.
pub fn read_float_image(path: &Path) -> Result<Image, ImageError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let parse: fn(&[u8]) -> Result<Image, String> = match ext.as_str() {
        "hdr" => parse_hdr,
        "exr" => parse_exr,
        "pfm" => |bytes| parse_pfm(bytes)?.to_image(),
        _ => {
            let message = format!("unknown image format \"{ext}\" (expected .hdr, .exr or .pfm)");
            return Err(ImageError::io(path, message));
        }
    };
    let bytes = crate::input::read(path).map_err(|m| ImageError::io(path, m))?;
    parse(&bytes).map_err(|m| ImageError::io(path, m))
}

/// Parses a Radiance `.hdr` (RGBE) file, one scanline at a time, into pixels reserved
/// (fallibly) once the header's size is checked and filled only as the data decodes: a
/// short file claiming a huge size costs no more than it holds.
pub fn parse_hdr(bytes: &[u8]) -> Result<Image, String> {
    let loader = radiant::Loader::new(bytes).map_err(|e| e.to_string())?;
    let (w, h) = (loader.width, loader.height);
    check_size(w as u64, h as u64)?;
    let mut pixels = crate::memory::try_with_capacity(w * h, "the HDR map")?;
    let mut row = crate::memory::try_vec(w, radiant::Rgb::zero(), "a scanline")?;
    let mut scanlines = loader.scanlines();
    for _ in 0..h {
        scanlines.read_scanline(&mut row).map_err(|e| e.to_string())?;
        pixels.extend(row.iter().map(|p| Rgb::new(p.r, p.g, p.b)));
    }
    Ok(Image { width: w as u32, height: h as u32, pixels })
}

/// The folder an output file goes to.
fn output_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The temporary files being written now: what [`remove_pending_outputs`] removes when a
/// signal ends the process (exit does not run destructors).
static PENDING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes the temporary files of writes under way (for a signal handler that exits).
pub fn remove_pending_outputs() {
    let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
    for tmp in pending.iter() {
        let _ = std::fs::remove_file(tmp);
    }
}

/// Runs `f` with `tmp` registered as a pending output.
fn while_pending<T>(tmp: &Path, f: impl FnOnce() -> T) -> T {
    PENDING.lock().unwrap_or_else(|e| e.into_inner()).push(tmp.to_path_buf());
    let out = f();
    PENDING.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != tmp);
    out
}

/// Runs `write` on a temporary file in `path`'s folder, then renames it to `path`; on
/// error (or a signal, see [`remove_pending_outputs`]) the temporary file is removed.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), ImageError> {
    check_output(path)?;
    write_target(path, write)
}

/// [`write_atomically`] for any file ray2 writes, its target checked by [`check_target`].
pub fn write_target(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), ImageError> {
    check_target(path)?;
    let dir = output_dir(path);
    let tmp =
        tempfile::Builder::new().prefix(".ray2-").tempfile_in(dir).map_err(|e| ImageError::io(path, e))?;
    let tmp_path = tmp.path().to_path_buf();
    while_pending(&tmp_path, || {
        let mut tmp = tmp;
        write(tmp.as_file_mut()).map_err(|e| ImageError::io(path, e))?;
        tmp.as_file().sync_all().map_err(|e| ImageError::io(path, e))?;
        // The temporary file is created private (0600); the result is an ordinary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let readable = std::fs::Permissions::from_mode(0o644);
            tmp.as_file().set_permissions(readable).map_err(|e| ImageError::io(path, e))?;
        }
        tmp.persist(path).map_err(|e| ImageError::io(path, e.error))?;
        Ok(())
    })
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
        assert_eq!(pfm::read_pfm(&pfm).unwrap().to_image().unwrap(), img);
        let exr = dir.path().join("x.exr");
        img.save(&exr).unwrap();
        assert_eq!(parse_exr(&std::fs::read(&exr).unwrap()).unwrap(), img);
        assert_eq!(read_float_image(&exr).unwrap(), img);
        assert_eq!(read_float_image(&pfm).unwrap(), img);
    }

    #[test]
    fn an_exr_reads_as_its_display_window() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("one.exr");
        let mut one = Image::new(1, 1);
        one.pixels[0] = Rgb::new(2.0, 3.0, 4.0);
        let info =
            PartInfo { scene: "s".into(), samples: 1, version: "v".into(), tile: None, width: 8, height: 4 };
        write_part(&path, &one, crate::region::Region { x0: 5, x1: 6, y0: 3, y1: 4 }, &info).unwrap();
        let map = parse_exr(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!((map.width, map.height), (8, 4));
        assert_eq!(map.pixels[3 * 8 + 5], Rgb::new(2.0, 3.0, 4.0));
        assert_eq!(map.pixels.iter().filter(|p| p.is_black()).count(), 31, "black outside the data window");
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
