//! Portable Float Map files.
//!
//! Header: `PF` (RGB) or `Pf` (grey), width, height and scale as whitespace-separated
//! words, one whitespace byte, then `W·H·channels` float32 values. A negative scale means
//! little-endian, a positive one big-endian. Rows are stored **bottom-up**.

use super::{Image, ImageError};
use crate::math::Rgb;
use std::io::Write;
use std::path::Path;

/// A float RGB image in file order: row 0 is the first row stored (the bottom one).
#[derive(Clone, Debug, PartialEq)]
pub struct Pfm {
    pub width: usize,
    pub height: usize,
    /// `3·width·height` values, RGB interleaved.
    pub data: Vec<f32>,
}

impl Pfm {
    /// Pixel `(x, row)` in file order.
    pub fn get(&self, x: usize, row: usize) -> Rgb {
        let k = 3 * (row * self.width + x);
        Rgb::new(self.data[k], self.data[k + 1], self.data[k + 2])
    }

    /// As an [`Image`] (top row first).
    pub fn to_image(&self) -> Result<Image, String> {
        let mut img = Image::try_new(self.width as u32, self.height as u32)?;
        for row in 0..self.height {
            for x in 0..self.width {
                img.pixels[(self.height - 1 - row) * self.width + x] = self.get(x, row);
            }
        }
        Ok(img)
    }
}

/// Splits off the next whitespace-separated header word.
fn word(bytes: &[u8], at: &mut usize) -> Option<String> {
    while bytes.get(*at).is_some_and(u8::is_ascii_whitespace) {
        *at += 1;
    }
    let start = *at;
    while bytes.get(*at).is_some_and(|b| !b.is_ascii_whitespace()) {
        *at += 1;
    }
    (start < *at && *at - start < 32).then(|| String::from_utf8_lossy(&bytes[start..*at]).into_owned())
}

/// Parses PFM bytes; errors are plain messages.
pub fn parse_pfm(bytes: &[u8]) -> Result<Pfm, String> {
    let mut at = 0;
    let channels = match word(bytes, &mut at).as_deref() {
        Some("PF") => 3,
        Some("Pf") => 1,
        _ => return Err("not a PFM file (it must start with PF or Pf)".to_string()),
    };
    let mut number = |what: &str| word(bytes, &mut at).ok_or_else(|| format!("truncated header: no {what}"));
    let (w, h, scale) = (number("width")?, number("height")?, number("scale")?);
    let width: usize = w.parse().map_err(|_| format!("bad width \"{w}\""))?;
    let height: usize = h.parse().map_err(|_| format!("bad height \"{h}\""))?;
    let scale: f32 = scale.parse().map_err(|_| format!("bad scale \"{scale}\""))?;
    super::check_size(width as u64, height as u64)?;
    if scale == 0.0 || !scale.is_finite() {
        return Err(format!("bad scale {scale} (its sign gives the byte order)"));
    }
    at += 1; // the single whitespace byte after the scale
    let count = width * height * channels;
    let body = bytes.get(at..).unwrap_or_default();
    if body.len() < count * 4 {
        return Err(format!(
            "truncated data: {width}×{height} needs {} bytes, the file has {}",
            count * 4,
            body.len()
        ));
    }
    let little = scale < 0.0;
    let values = body[..count * 4].chunks_exact(4).map(|b| {
        let b = [b[0], b[1], b[2], b[3]];
        if little {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    });
    let mut data = crate::memory::try_with_capacity(3 * width * height, "the PFM's pixels")?;
    if channels == 3 {
        data.extend(values);
    } else {
        data.extend(values.flat_map(|v| [v, v, v]));
    }
    Ok(Pfm { width, height, data })
}

/// Reads a PFM file.
pub fn read_pfm(path: &Path) -> Result<Pfm, ImageError> {
    let bytes = crate::input::read(path).map_err(|e| ImageError::io(path, e))?;
    parse_pfm(&bytes).map_err(|e| ImageError::io(path, e))
}

/// Writes `img` as little-endian RGB PFM (rows bottom-up).
pub fn write_pfm(w: impl Write, img: &Image) -> Result<(), String> {
    let mut w = std::io::BufWriter::new(w);
    let io = |e: std::io::Error| e.to_string();
    write!(w, "PF\n{} {}\n-1.0\n", img.width, img.height).map_err(io)?;
    for row in img.pixels.chunks_exact(img.width as usize).rev() {
        for p in row {
            for c in p.to_array() {
                w.write_all(&c.to_le_bytes()).map_err(io)?;
            }
        }
    }
    w.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_byte_orders_bottom_up() {
        let mut big = b"PF\n1 2\n1.0\n".to_vec();
        for v in [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0] {
            big.extend(v.to_be_bytes());
        }
        let mut little = b"PF 1 2 -1.0 ".to_vec();
        for v in [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0] {
            little.extend(v.to_le_bytes());
        }
        for bytes in [big, little] {
            let p = parse_pfm(&bytes).unwrap();
            assert_eq!(p.get(0, 0), Rgb::new(1.0, 2.0, 3.0));
            // File row 0 is the bottom: the image's top row is file row 1.
            assert_eq!(p.to_image().unwrap().pixels[0], Rgb::new(4.0, 5.0, 6.0));
        }
    }

    #[test]
    fn grey_expands_to_rgb() {
        let mut bytes = b"Pf\n1 1\n-1\n".to_vec();
        bytes.extend(0.5f32.to_le_bytes());
        assert_eq!(parse_pfm(&bytes).unwrap().get(0, 0), Rgb::new(0.5, 0.5, 0.5));
    }

    #[test]
    fn rejects_broken_files() {
        let err = |b: &[u8]| parse_pfm(b).unwrap_err();
        assert!(err(b"P6\n1 1\n255\n").contains("not a PFM"));
        assert!(err(b"PF\n1").contains("no height"));
        assert!(err(b"PF\n1 x\n-1\n").contains("bad height"));
        assert!(err(b"PF\n100000 100000\n-1\n").contains("more than the 268435456 accepted"));
        assert!(err(b"PF\n0 5\n-1\n").contains("needs at least one"));
        assert!(err(b"PF\n2 2\n-1\n\0\0\0\0").contains("truncated data"));
        assert!(err(b"PF\n1 1\n0\n").contains("bad scale"));
    }
}
