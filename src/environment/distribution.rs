//! A piecewise-constant distribution over the cells of a `cols × rows` grid on `[0, 1)²`
//! (Pharr, Jakob and Humphreys, *Physically Based Rendering*, §13.6.7): a marginal CDF
//! over the rows and one conditional CDF per row.
//!
//! With weights `w(i, j) ≥ 0` (column `i`, row `j`) and `W = Σ w`, cell `(i, j)` is picked
//! with probability `P(i, j) = w(i, j)/W` and the point is uniform inside it, so the
//! density over the square is `p(x, y) = P(i, j)·cols·rows`. Sampling inverts the CDFs:
//! row `j` with `M[j] ≤ u.y < M[j + 1]`, column `i` with `C_j[i] ≤ u.x < C_j[i + 1]`,
//! and the offsets inside the cell are where `u` falls between the two CDF values. Only
//! the CDFs are kept (`P` is their difference, exactly what sampling picks with), with a
//! guide table per CDF (Chen and Asau, 1974): for `K` equal steps of `u`, where the cell
//! holding `b/K` starts, so an inversion searches a few cells instead of the whole CDF.

use crate::math::Vec2;
use crate::memory::try_vec;

#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    cols: usize,
    rows: usize,
    /// `M[0..=rows]`: `M[j]` the probability of the rows before `j`.
    marginal: Vec<f32>,
    /// `C_j[0..=cols]` for each row `j` in turn (`cols + 1` values each).
    conditional: Vec<f32>,
    /// The marginal's guide table, and the conditionals' one after another
    /// (`guide_len(cols)` each).
    marginal_guide: Vec<u32>,
    conditional_guide: Vec<u32>,
}

/// Cells per guide step: a search covers about this many cells (and their neighbours).
const CELLS_PER_STEP: usize = 8;

/// The entries of the guide table of a CDF over `n` cells: `K + 1` for `K = ⌈n/8⌉` steps.
fn guide_len(n: usize) -> usize {
    n.div_ceil(CELLS_PER_STEP) + 1
}

/// The guide table of `cdf` into `guide`: entry `b` is the number of CDF values `≤ b/K`.
fn fill_guide(cdf: &[f32], guide: &mut [u32]) {
    let steps = guide.len() - 1;
    for (b, g) in guide.iter_mut().enumerate() {
        let u = b as f32 / steps as f32;
        *g = cdf.partition_point(|&c| c <= u) as u32;
    }
}

/// The largest `f32` below 1: offsets inside a cell stay below its far edge.
const ONE_BELOW: f32 = 1.0 - f32::EPSILON / 2.0;

/// Normalizes running sums `cdf[0..=n]` (`cdf[0] = 0`) to end at exactly 1; an all-zero
/// row becomes uniform (it is never picked, but its CDF stays valid).
fn normalize(cdf: &mut [f32], sums: &[f64]) {
    let n = sums.len() - 1;
    let total = sums[n];
    for (c, s) in cdf.iter_mut().zip(sums) {
        *c = if total > 0.0 { (s / total) as f32 } else { 0.0 };
    }
    if total <= 0.0 {
        for (k, c) in cdf.iter_mut().enumerate() {
            *c = k as f32 / n as f32;
        }
    }
    cdf[n] = 1.0;
}

/// The cell of `cdf` holding `u`, the offset of `u` inside it in `[0, 1)` and the cell's
/// probability. Cells of probability 0 are never returned for `u < 1`. The count of CDF
/// values `≤ u` lies between the guide entries of the steps around `u` (one step of
/// slack either side for rounding in `u·K`), so the search is over those cells only and
/// finds what a search over the whole CDF finds.
fn invert(cdf: &[f32], guide: &[u32], u: f32) -> (usize, f32, f32) {
    let steps = guide.len() - 1;
    let b = ((u * steps as f32) as usize).min(steps);
    let (lo, hi) = (guide[b.saturating_sub(1)] as usize, guide[(b + 2).min(steps)] as usize);
    let count = lo + cdf[lo..hi].partition_point(|&c| c <= u);
    let i = count.saturating_sub(1).min(cdf.len() - 2);
    let p = cdf[i + 1] - cdf[i];
    let t = if p > 0.0 { ((u - cdf[i]) / p).clamp(0.0, ONE_BELOW) } else { 0.5 };
    (i, t, p)
}

impl Distribution2D {
    /// The distribution of the weights `weight(i, j)` (negative and non-finite weights
    /// count as 0); `None` when they are all 0. Fails when its memory cannot be had.
    pub fn new(
        cols: usize,
        rows: usize,
        weight: impl Fn(usize, usize) -> f32 + Sync,
    ) -> Result<Option<Distribution2D>, String> {
        use rayon::prelude::*;
        let mut conditional = try_vec(rows * (cols + 1), 0.0, "the environment's sampling distribution")?;
        // Rows in parallel: each its running sums (in f64) normalized, and its total.
        let totals: Vec<f64> = conditional
            .par_chunks_exact_mut(cols + 1)
            .enumerate()
            .map(|(j, cdf)| {
                let mut sums = vec![0.0f64; cols + 1];
                for i in 0..cols {
                    let w = weight(i, j);
                    sums[i + 1] = sums[i] + if w.is_finite() && w > 0.0 { f64::from(w) } else { 0.0 };
                }
                normalize(cdf, &sums);
                sums[cols]
            })
            .collect();
        let mut row_sums = vec![0.0f64; rows + 1];
        for (j, t) in totals.iter().enumerate() {
            row_sums[j + 1] = row_sums[j] + t;
        }
        if row_sums[rows] <= 0.0 {
            return Ok(None);
        }
        let mut marginal = vec![0.0; rows + 1];
        normalize(&mut marginal, &row_sums);
        let mut marginal_guide = vec![0; guide_len(rows)];
        fill_guide(&marginal, &mut marginal_guide);
        let g = guide_len(cols);
        let mut conditional_guide = try_vec(rows * g, 0, "the environment's sampling distribution")?;
        conditional_guide
            .par_chunks_exact_mut(g)
            .zip(conditional.par_chunks_exact(cols + 1))
            .for_each(|(guide, cdf)| fill_guide(cdf, guide));
        Ok(Some(Distribution2D { cols, rows, marginal, conditional, marginal_guide, conditional_guide }))
    }

    fn row(&self, j: usize) -> &[f32] {
        &self.conditional[j * (self.cols + 1)..(j + 1) * (self.cols + 1)]
    }

    /// A point of `[0, 1)²` drawn with density `p` from `u ∈ [0, 1)²`, and `p` there.
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (j, dy, pj) = invert(&self.marginal, &self.marginal_guide, u.y);
        let g = guide_len(self.cols);
        let (i, dx, pi) = invert(self.row(j), &self.conditional_guide[j * g..(j + 1) * g], u.x);
        let at = Vec2::new((i as f32 + dx) / self.cols as f32, (j as f32 + dy) / self.rows as f32);
        (at.min(Vec2::splat(ONE_BELOW)), pj * pi * (self.cols * self.rows) as f32)
    }

    /// The density `p` at a point of `[0, 1]²` (clamped into the grid).
    pub fn pdf(&self, at: Vec2) -> f32 {
        let (i, j) = self.cell(at);
        let c = self.row(j);
        (self.marginal[j + 1] - self.marginal[j]) * (c[i + 1] - c[i]) * (self.cols * self.rows) as f32
    }

    /// Asks for the conditional CDF values [`Distribution2D::pdf`] will read at `at`.
    pub fn prefetch(&self, at: Vec2) {
        let (i, j) = self.cell(at);
        crate::prefetch::prefetch(&self.row(j)[i]);
    }

    /// The cell `(i, j)` holding a point of `[0, 1]²` (clamped into the grid).
    fn cell(&self, at: Vec2) -> (usize, usize) {
        let cell = |x: f32, n: usize| ((x * n as f32) as usize).min(n - 1);
        (cell(at.x, self.cols), cell(at.y, self.rows))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_picked_by_weight_and_empty_ones_never() {
        // 3×2 weights: row 0 = 1 0 3, row 1 = 0 0 0 → P(0,0) = 1/4, P(2,0) = 3/4.
        let w = [[1.0, 0.0, 3.0], [0.0, 0.0, 0.0]];
        let d = Distribution2D::new(3, 2, |i, j| w[j][i]).unwrap().unwrap();
        assert_eq!(d.pdf(Vec2::new(0.1, 0.2)), 0.25 * 6.0);
        assert_eq!(d.pdf(Vec2::new(0.9, 0.2)), 0.75 * 6.0);
        assert_eq!(d.pdf(Vec2::new(0.5, 0.2)), 0.0);
        assert_eq!(d.pdf(Vec2::new(0.9, 0.8)), 0.0);
        let n = 64;
        let mut picked = [0; 6];
        for a in 0..n {
            for b in 0..n {
                let u = Vec2::new((a as f32 + 0.5) / n as f32, (b as f32 + 0.5) / n as f32);
                let (at, p) = d.sample(u);
                assert_eq!(p, d.pdf(at), "at {at}");
                assert!(at.x < 1.0 && at.y < 1.0);
                picked[(at.y * 2.0) as usize * 3 + (at.x * 3.0) as usize] += 1;
            }
        }
        assert_eq!(picked, [n * n / 4, 0, 3 * n * n / 4, 0, 0, 0]);
    }

    #[test]
    fn the_point_is_uniform_inside_its_cell() {
        let d = Distribution2D::new(2, 1, |i, _| [1.0, 3.0][i]).unwrap().unwrap();
        // u.x = 0.25 + 0.75·t lands at x = ½ + t/2 in the second cell.
        for t in [0.0, 0.5, 0.9] {
            let (at, _) = d.sample(Vec2::new(0.25 + 0.75 * t, 0.5));
            assert!((at.x - (0.5 + t / 2.0)).abs() < 1e-6 && (at.y - 0.5).abs() < 1e-6, "{t}: {at}");
        }
    }

    #[test]
    fn guided_inversion_finds_what_a_full_search_finds() {
        // 37 cells of uneven weight, runs of empty ones among them.
        let w = |i: usize| if i % 5 == 2 || (10..17).contains(&i) { 0.0 } else { 1.0 + (i * i % 7) as f32 };
        let mut cdf = vec![0.0; 38];
        let sums: Vec<f64> = (0..=37).map(|n| (0..n).map(|i| f64::from(w(i))).sum()).collect();
        normalize(&mut cdf, &sums);
        let mut guide = vec![0; guide_len(37)];
        fill_guide(&cdf, &mut guide);
        for k in 0..100_000 {
            let u = k as f32 / 100_000.0;
            let full = cdf.partition_point(|&c| c <= u).saturating_sub(1).min(36);
            assert_eq!(invert(&cdf, &guide, u).0, full, "u = {u}");
        }
        for u in [0.0, 1.0 - f32::EPSILON, 0.5 - f32::EPSILON, 0.25] {
            let full = cdf.partition_point(|&c| c <= u).saturating_sub(1).min(36);
            assert_eq!(invert(&cdf, &guide, u).0, full, "u = {u}");
        }
    }

    #[test]
    fn nothing_to_sample_gives_none() {
        assert_eq!(Distribution2D::new(4, 4, |_, _| 0.0), Ok(None));
        assert_eq!(Distribution2D::new(2, 2, |_, _| f32::NAN), Ok(None));
        assert_eq!(Distribution2D::new(2, 2, |_, _| -1.0), Ok(None));
    }
}
