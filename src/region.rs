//! A part of the image to render: pixel bounds, half-open, `y` counted from the top row
//! (as pbrt's `--pixelbounds`). A whole render is the region that covers the image.
//!
//! Tiles (`--tile I/N`) are bands of whole rows: tile `i` of `n` covers the rows
//! `⌊i·H/n⌋ … ⌊(i+1)·H/n⌋`, so every tile has `⌊H/n⌋` or `⌈H/n⌉` rows (balanced for any
//! `n ≤ H`) and the tiles cover the image exactly once.

/// Pixel bounds `[x0, x1) × [y0, y1)`, `y` from the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
}

impl Region {
    /// The whole `width`×`height` image.
    pub fn full(width: u32, height: u32) -> Region {
        Region { x0: 0, x1: width, y0: 0, y1: height }
    }

    /// Tile `i` of `n` of a `width`×`height` image (see the module docs).
    pub fn tile(i: u32, n: u32, width: u32, height: u32) -> Result<Region, String> {
        if n == 0 || i >= n {
            return Err(format!("tile {i}/{n}: the index must be below the count, and the count at least 1"));
        }
        if n > height {
            return Err(format!("{n} tiles are more than the image's {height} rows"));
        }
        let row = |k: u32| (u64::from(k) * u64::from(height) / u64::from(n)) as u32;
        Ok(Region { x0: 0, x1: width, y0: row(i), y1: row(i + 1) })
    }

    /// The region `X0,X1,Y0,Y1` of `--crop`, which must be non-empty and inside the image.
    pub fn crop(spec: &str, width: u32, height: u32) -> Result<Region, String> {
        let v: Vec<u32> = spec
            .split(',')
            .map(|w| w.trim().parse().ok())
            .collect::<Option<_>>()
            .filter(|v: &Vec<u32>| v.len() == 4)
            .ok_or_else(|| format!("--crop must be X0,X1,Y0,Y1 (four whole numbers), found \"{spec}\""))?;
        let r = Region { x0: v[0], x1: v[1], y0: v[2], y1: v[3] };
        if r.x0 >= r.x1 || r.y0 >= r.y1 || r.x1 > width || r.y1 > height {
            return Err(format!(
                "--crop {spec} is not a non-empty region of the {width}×{height} image (half-open bounds)"
            ));
        }
        Ok(r)
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// The pixels: width × height.
    pub fn area(&self) -> u64 {
        u64::from(self.width()) * u64::from(self.height())
    }

    /// The pixels both regions hold, if any.
    pub fn intersection(&self, other: &Region) -> Option<Region> {
        let r = Region {
            x0: self.x0.max(other.x0),
            x1: self.x1.min(other.x1),
            y0: self.y0.max(other.y0),
            y1: self.y1.min(other.y1),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_image_once_and_are_balanced() {
        for (n, h) in [(1, 1), (7, 64), (7, 7), (300, 1000), (3, 10)] {
            let tiles: Vec<Region> = (0..n).map(|i| Region::tile(i, n, 5, h).unwrap()).collect();
            assert_eq!(tiles[0].y0, 0);
            assert_eq!(tiles[n as usize - 1].y1, h);
            for pair in tiles.windows(2) {
                assert_eq!(pair[0].y1, pair[1].y0, "no gap, no overlap");
            }
            let (lo, hi) = (h / n, h.div_ceil(n));
            assert!(tiles.iter().all(|t| (lo..=hi).contains(&t.height()) && t.width() == 5));
        }
        assert!(Region::tile(7, 7, 5, 64).is_err());
        assert!(Region::tile(0, 65, 5, 64).unwrap_err().contains("more than the image's 64 rows"));
    }

    #[test]
    fn crops_are_checked() {
        assert_eq!(Region::crop("1,3,0,2", 4, 4).unwrap(), Region { x0: 1, x1: 3, y0: 0, y1: 2 });
        for bad in ["1,1,0,2", "0,5,0,1", "0,1,2", "a,b,c,d", "0,1,0,1,2"] {
            assert!(Region::crop(bad, 4, 4).is_err(), "{bad}");
        }
    }

    #[test]
    fn intersections_and_areas() {
        let a = Region { x0: 0, x1: 4, y0: 0, y1: 4 };
        assert_eq!(a.area(), 16);
        let b = Region { x0: 2, x1: 6, y0: 3, y1: 5 };
        assert_eq!(a.intersection(&b), Some(Region { x0: 2, x1: 4, y0: 3, y1: 4 }));
        assert_eq!(a.intersection(&Region { x0: 4, x1: 6, y0: 0, y1: 4 }), None, "touching, not sharing");
    }
}
