//! `ray2 merge`: assembles image parts (see [`crate::image::Part`]) into the whole image
//! by their data windows. It knows images and part headers only, never scenes.
//!
//! Parts must agree on the scene fingerprint, sample count, ray2 version, image size and
//! tile count; they must not overlap and must cover the image. A hole made by missing
//! tiles is reported by their indices in Slurm's `--array` syntax (`3,9-11`), the list a
//! retry resubmits.

use crate::image::{Image, Part};
use crate::math::Rgb;
use std::path::PathBuf;

/// A part and the file it came from (for messages).
pub type NamedPart = (PathBuf, Part);

/// The runs `(first, last)` of `0..count` that no part has, in ascending order (as many
/// as there are parts at most, plus one, whatever `count` a header claims).
pub fn missing_tiles(parts: &[NamedPart], count: u32) -> Vec<(u32, u32)> {
    let mut present: Vec<u32> = parts.iter().filter_map(|(_, p)| p.info.tile).map(|(i, _)| i).collect();
    present.retain(|&i| i < count);
    present.sort_unstable();
    present.dedup();
    let mut runs = Vec::new();
    let mut next = 0;
    for &i in present.iter().chain(std::iter::once(&count)) {
        if i > next {
            runs.push((next, i - 1));
        }
        next = i + 1;
    }
    runs
}

/// `runs` (ascending) in Slurm's `--array` syntax: a run of several indices as `a-b`, a
/// single one alone, comma-separated (`3,9-11`); empty for none.
pub fn array_syntax(runs: &[(u32, u32)]) -> String {
    let run = |&(a, b): &(u32, u32)| if a == b { a.to_string() } else { format!("{a}-{b}") };
    runs.iter().map(run).collect::<Vec<_>>().join(",")
}

/// The tile count the parts agree on (`None` for crops), after checking that every part
/// belongs to the same render as the first.
pub fn check_same_render(parts: &[NamedPart]) -> Result<Option<u32>, String> {
    let Some((first_path, first)) = parts.first() else {
        return Err("no parts to merge".to_string());
    };
    let f = &first.info;
    for (path, p) in &parts[1..] {
        let i = &p.info;
        let differs = if i.scene != f.scene {
            Some("scene")
        } else if (i.width, i.height) != (f.width, f.height) {
            Some("image size")
        } else if i.samples != f.samples {
            Some("sample count")
        } else if i.version != f.version {
            Some("ray2 version")
        } else if i.tile.map(|t| t.1) != f.tile.map(|t| t.1) {
            Some("tile count")
        } else {
            None
        };
        if let Some(what) = differs {
            return Err(format!(
                "{}: a part of another render than {} (its {what} differs)",
                path.display(),
                first_path.display()
            ));
        }
    }
    Ok(f.tile.map(|t| t.1))
}

/// Assembles `parts` into the whole image: refuses parts of different renders, overlaps
/// (naming both parts and the first pixel they share, in the later part's row order) and
/// holes (naming the missing tiles, or counting the pixels). Both are found from the
/// parts' windows before the whole image's memory is taken (a header may claim 2²⁸
/// pixels). A NaN or infinite pixel is written black, as `render` writes it; the count of
/// them is returned with the image (for the same warning).
pub fn merge(parts: &[NamedPart]) -> Result<(Image, u64), String> {
    let tiles = check_same_render(parts)?;
    let info = &parts[0].1.info;
    let (w, h) = (info.width, info.height);
    for (k, (path, p)) in parts.iter().enumerate() {
        let shared =
            parts[..k].iter().filter_map(|(other, q)| Some((p.window.intersection(&q.window)?, other)));
        if let Some((r, other)) = shared.min_by_key(|(r, _)| (r.y0, r.x0)) {
            return Err(format!(
                "{} overlaps {} (pixel {}, {})",
                path.display(),
                other.display(),
                r.x0,
                r.y0
            ));
        }
    }
    // Disjoint windows inside the image (`read_part` checks that): the holes are the rest.
    let covered: u64 = parts.iter().map(|(_, p)| p.window.area()).sum();
    let holes = u64::from(w) * u64::from(h) - covered;
    if holes > 0 {
        return Err(holes_message(parts, tiles, holes));
    }
    let mut image = Image::try_new(w, h)?;
    let mut non_finite = 0;
    for (_, p) in parts {
        let r = p.window;
        for (y, row) in (r.y0..r.y1).zip(p.image.pixels.chunks_exact(r.width() as usize)) {
            let at = (y * w + r.x0) as usize;
            for (out, &pixel) in image.pixels[at..at + row.len()].iter_mut().zip(row) {
                *out = if pixel.is_finite() { pixel } else { Rgb::BLACK };
                non_finite += u64::from(!pixel.is_finite());
            }
        }
    }
    Ok((image, non_finite))
}

/// What is missing when `holes` pixels are covered by no part: the missing tiles of a
/// tiled render, else the count.
fn holes_message(parts: &[NamedPart], tiles: Option<u32>, holes: u64) -> String {
    let missing = tiles.map(|n| (n, missing_tiles(parts, n))).filter(|(_, runs)| !runs.is_empty());
    match missing {
        Some((n, runs)) => format!("missing tiles {} of {n}", array_syntax(&runs)),
        None => format!("{holes} pixels are covered by no part"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::PartInfo;
    use crate::region::Region;

    fn part(tile: Option<(u32, u32)>, window: Region, value: f32) -> NamedPart {
        let mut image = Image::new(window.width(), window.height());
        image.pixels.iter_mut().for_each(|p| *p = Rgb::splat(value));
        let info = PartInfo { scene: "s".into(), samples: 1, version: "v".into(), tile, width: 4, height: 6 };
        (PathBuf::from(format!("p{value}.exr")), Part { info, window, image })
    }

    fn tile(i: u32, n: u32) -> NamedPart {
        part(Some((i, n)), Region::tile(i, n, 4, 6).unwrap(), i as f32)
    }

    #[test]
    fn array_syntax_joins_runs() {
        assert_eq!(array_syntax(&[]), "");
        assert_eq!(array_syntax(&[(3, 3)]), "3");
        assert_eq!(array_syntax(&[(3, 3), (9, 11)]), "3,9-11");
        assert_eq!(array_syntax(&[(0, 2), (5, 5), (7, 8)]), "0-2,5,7-8");
    }

    #[test]
    fn tiles_merge_in_place_and_holes_name_the_missing() {
        let all: Vec<NamedPart> = (0..3).map(|i| tile(i, 3)).collect();
        let (img, non_finite) = merge(&all).unwrap();
        assert_eq!(non_finite, 0);
        // Rows 0–1 are tile 0, rows 2–3 tile 1, rows 4–5 tile 2.
        assert_eq!(img.pixels[0].r, 0.0);
        assert_eq!(img.pixels[4 * 3].r, 1.0);
        assert_eq!(img.pixels[4 * 5 + 3].r, 2.0);
        let some = [tile(1, 3)];
        assert_eq!(merge(&some).unwrap_err(), "missing tiles 0,2 of 3");
        assert_eq!(missing_tiles(&some, 3), vec![(0, 0), (2, 2)]);
        // Runs, not one entry per index: a header's count sets no allocation.
        assert_eq!(missing_tiles(&some, 1 << 30), vec![(0, 0), (2, (1 << 30) - 1)]);
        assert_eq!(missing_tiles(&[], 4), vec![(0, 3)]);
    }

    #[test]
    fn non_finite_pixels_merge_black_and_are_counted() {
        let mut parts: Vec<NamedPart> = (0..3).map(|i| tile(i, 3)).collect();
        parts[1].1.image.pixels[0] = Rgb::new(f32::NAN, 1.0, 1.0);
        parts[2].1.image.pixels[3] = Rgb::splat(f32::INFINITY);
        let (img, non_finite) = merge(&parts).unwrap();
        assert_eq!(non_finite, 2);
        assert_eq!((img.pixels[4 * 2], img.pixels[4 * 4 + 3]), (Rgb::BLACK, Rgb::BLACK));
    }

    #[test]
    fn overlaps_and_other_renders_are_refused() {
        let overlap = [tile(0, 3), part(None, Region { x0: 1, x1: 2, y0: 1, y1: 3 }, 9.0)];
        assert!(merge(&overlap).unwrap_err().contains("tile count"), "a crop among tiles");
        let crops = [
            part(None, Region { x0: 0, x1: 4, y0: 0, y1: 4 }, 1.0),
            part(None, Region { x0: 1, x1: 2, y0: 3, y1: 6 }, 2.0),
        ];
        assert_eq!(merge(&crops).unwrap_err(), "p2.exr overlaps p1.exr (pixel 1, 3)");
        let mut other = tile(1, 3);
        other.1.info.samples = 4;
        assert!(merge(&[tile(0, 3), other]).unwrap_err().contains("its sample count differs"));
        let holes = [part(None, Region { x0: 0, x1: 4, y0: 0, y1: 5 }, 1.0)];
        assert_eq!(merge(&holes).unwrap_err(), "4 pixels are covered by no part");
    }
}
