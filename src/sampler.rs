//! Reproducible random numbers for the stochastic parts of a render: the lens, area
//! lights, rough reflections and the environment samples of glossy hits (which dimension
//! each uses: [`crate::render`]).
//!
//! Eye sample `k` of pixel `(x, y)` draws from its own generator (PCG), seeded by a hash of
//! `(seed, x, y, k)` (the scene's `seed`), so a render is the same whatever the thread
//! count or tile order.
//! Two-dimensional samples are stratified over the `s×s` eye samples of a pixel: in
//! dimension `d` eye sample `k` gets cell `π_d(k)`
//! of an `s×s` grid over `[0, 1)²`, jittered uniformly inside it, where `π_d` is a
//! pseudo-random permutation of `0..s²` per pixel and dimension (Kensler, "Correlated
//! Multi-Jittered Sampling", 2013). Each point is uniform on `[0, 1)²` (estimates stay
//! unbiased) and the `s²` points of a pixel cover every cell once (noise falls as `1/s²`
//! rather than `1/s` for smooth integrands).

use crate::math::Vec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use strength_reduce::StrengthReducedU32;

/// The random numbers of one pixel, one eye sample at a time.
pub struct Sampler {
    pixel: u64,
    /// The pixel's grid of eye samples, one point each.
    strata: Strata,
    k: u32,
    /// The current eye sample's next dimension.
    next: u32,
    rng: Pcg64Mcg,
}

/// The splitmix64 finalizer: a bijective 64-bit mix.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

/// Kensler's hashed permutations of `0..l`, one per key `p`: invertible steps on the
/// smallest power-of-two range holding `l` (`mask + 1`), cycle-walked until the value
/// falls in `0..l`, then rotated by `p`.
#[derive(Clone, Copy, Debug)]
struct Permutation {
    /// `l`, divided by multiplication (no division per point).
    len: StrengthReducedU32,
    mask: u32,
}

impl Permutation {
    fn new(l: u32) -> Permutation {
        let mut w = l - 1;
        w |= w >> 1;
        w |= w >> 2;
        w |= w >> 4;
        w |= w >> 8;
        w |= w >> 16;
        Permutation { len: StrengthReducedU32::new(l), mask: w }
    }

    /// Where permutation `p` sends `i ∈ 0..l`.
    fn apply(&self, mut i: u32, p: u32) -> u32 {
        let (w, l) = (self.mask, self.len.get());
        loop {
            i ^= p;
            i = i.wrapping_mul(0xe170893d);
            i ^= p >> 16;
            i ^= (i & w) >> 4;
            i ^= p >> 8;
            i = i.wrapping_mul(0x0929eb3f);
            i ^= p >> 23;
            i ^= (i & w) >> 1;
            i = i.wrapping_mul(1 | p >> 27);
            i = i.wrapping_mul(0x6935fa69);
            i ^= (i & w) >> 11;
            i = i.wrapping_mul(0x74dcb303);
            i ^= (i & w) >> 2;
            i = i.wrapping_mul(0x9e501cc3);
            i ^= (i & w) >> 2;
            i = i.wrapping_mul(0xc860a3df);
            i &= w;
            i ^= i >> 5;
            if i < l {
                // `(i + p) mod l` without overflowing u32: `i < l` and `p mod l < l`.
                let shifted = i + p % self.len;
                return if shifted >= l { shifted - l } else { shifted };
            }
        }
    }
}

/// The strata of one dimension of a pixel whose `side×side` eye samples take `r²` points
/// each: a grid `side·r` cells a side, eye sample `k`'s points cells `k·r² .. (k+1)·r²` of
/// its permutation. Built once and reused (it holds divisions by multiplication, which
/// cost a division each to set up).
#[derive(Clone, Copy, Debug)]
pub struct Strata {
    /// Points per eye sample, `r²`.
    points: u32,
    /// The grid's side `side·r`.
    columns: StrengthReducedU32,
    cells: Permutation,
}

impl Strata {
    /// The grid for `side×side` eye samples taking `r×r` points each (both at least 1).
    pub fn new(side: u32, r: u32) -> Strata {
        let columns = side.max(1) * r.max(1);
        Strata {
            points: r.max(1) * r.max(1),
            columns: StrengthReducedU32::new(columns),
            cells: Permutation::new(columns * columns),
        }
    }

    /// The points each eye sample takes, `r²`.
    pub fn points(&self) -> u32 {
        self.points
    }
}

impl Sampler {
    /// The sampler of pixel `(x, y)` whose eye samples take one point each of `strata`
    /// per dimension (`Strata::new(side, 1)` for `side×side` eye samples), drawing the
    /// render's random numbers number `seed`; [`Sampler::start`] begins an eye sample
    /// (and seeds its generator: until then it draws from a fixed state).
    pub fn new(seed: u64, x: u32, y: u32, strata: Strata) -> Sampler {
        let pixel = mix(mix(u64::from(x)) ^ u64::from(y) ^ seed.rotate_left(32));
        Sampler { pixel, strata, k: 0, next: 0, rng: Pcg64Mcg::new(0) }
    }

    /// Starts eye sample `k` (`0..side²`): its dimensions are handed out from 0 again.
    pub fn start(&mut self, k: u32) {
        self.k = k;
        self.next = 0;
        self.rng = Pcg64Mcg::seed_from_u64(mix(self.pixel ^ mix(u64::from(k) + 1)));
    }

    /// The current eye sample's next dimension. Dimensions are handed out in the order
    /// the render asks for them (pbrt's `Get2D`): the same decision of every eye sample of
    /// a pixel (its lens point, its first hit's glossy direction, …) falls in the same
    /// dimension as long as their paths agree, and is stratified across them.
    pub fn next_dimension(&mut self) -> u32 {
        self.next += 1;
        self.next - 1
    }

    /// A point of `[0, 1)²` in the next dimension: the current eye sample's stratum of the
    /// pixel's `side×side` grid, jittered.
    pub fn next_2d(&mut self) -> Vec2 {
        let d = self.next_dimension();
        let strata = self.strata;
        self.stratified_of(&strata, d, 0)
    }

    /// Passes over the next dimension (a lens the camera does not have): the generator
    /// advances as [`Sampler::next_2d`] would advance it, so the dimensions after it draw
    /// the same numbers, without the stratum's permutation.
    pub fn skip_2d(&mut self) {
        self.next_dimension();
        let _: (f32, f32) = (self.rng.gen(), self.rng.gen());
    }

    /// Point `j` of the `r²` points the current eye sample takes in dimension `d` of
    /// `strata` (built for this pixel's `side`): the pixel's `side²·r²` points in that
    /// dimension cover every cell of the `side·r` square grid once (eye sample `k`'s
    /// points are cells `π_d(k·r² + j)`), each jittered.
    pub fn stratified_of(&mut self, strata: &Strata, d: u32, j: u32) -> Vec2 {
        debug_assert!(j < strata.points && self.k * strata.points + j < strata.cells.len.get());
        let cell = strata.cells.apply(self.k * strata.points + j, mix(self.pixel ^ u64::from(d)) as u32);
        let (row, column) = StrengthReducedU32::div_rem(cell, strata.columns);
        let jitter = Vec2::new(self.rng.gen(), self.rng.gen());
        (Vec2::new(column as f32, row as f32) + jitter) / strata.columns.get() as f32
    }
}

/// Shirley and Chiu's concentric map of `[0, 1)²` onto the unit disk: uniform in area and
/// keeping strata compact (`r = a`, `φ = (π/4)·b/a` on the wedge where `|a| > |b|`, with
/// `(a, b) = 2u − 1`).
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let (a, b) = (2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
    if a == 0.0 && b == 0.0 {
        return Vec2::ZERO;
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (r, phi) =
        if a.abs() > b.abs() { (a, quarter * (b / a)) } else { (b, 2.0 * quarter - quarter * (a / b)) };
    Vec2::new(r * phi.cos(), r * phi.sin())
}

/// Veach's power heuristic for two strategies: the weight `p_a²/(p_a² + p_b²)` of a
/// sample strategy `a` drew with density `p_a` where strategy `b` has density `p_b`
/// (computed as `1/(1 + (p_b/p_a)²)`, which cannot overflow); 0 when `p_a` is 0. For a
/// strategy taking `n` samples, pass `n·p`.
pub fn power_heuristic(p_a: f32, p_b: f32) -> f32 {
    if p_a > 0.0 {
        1.0 / (1.0 + (p_b / p_a).powi(2))
    } else {
        0.0
    }
}

/// The balance heuristic for two strategies taking one sample each: the weight
/// `p_a/(p_a + p_b)` (computed as `1/(1 + p_b/p_a)`) of a sample strategy `a` drew with
/// density `p_a` where strategy `b` has density `p_b` (Veach and Guibas 1995; the 2018
/// framework's MISIntegrator); 0 when `p_a` is 0, and 0 when `p_b` is infinite.
pub fn balance(p_a: f32, p_b: f32) -> f32 {
    if p_a > 0.0 {
        1.0 / (1.0 + p_b / p_a)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_heuristic_weights_sum_to_one() {
        for (a, b) in [(1.0, 1.0), (2.0, 0.5), (1e-30, 1e30), (3e38, 1e-38), (0.7, 0.0)] {
            let sum = power_heuristic(a, b) + power_heuristic(b, a);
            assert!((sum - 1.0).abs() < 1e-6, "{a}, {b}: {sum}");
        }
        assert_eq!(power_heuristic(2.0, 1.0), 0.8);
        assert_eq!(power_heuristic(0.0, 1.0), 0.0);
    }

    #[test]
    fn permute_is_a_permutation() {
        for l in [1, 2, 3, 9, 16, 17, 100] {
            // p near u32::MAX: `i + p` must not overflow (it did in u32 arithmetic).
            for p in [0, 1, 0xdeadbeef, 12345, u32::MAX, u32::MAX - 5] {
                let permutation = Permutation::new(l);
                let mut seen: Vec<u32> = (0..l).map(|i| permutation.apply(i, p)).collect();
                seen.sort_unstable();
                assert_eq!(seen, (0..l).collect::<Vec<_>>(), "l = {l}, p = {p}");
            }
        }
    }

    #[test]
    fn each_eye_sample_gets_its_own_stratum_reproducibly() {
        let side = 4;
        let points = |x, y, d| {
            let strata = Strata::new(side, 1);
            let mut s = Sampler::new(0, x, y, strata);
            (0..side * side)
                .map(|k| {
                    s.start(k);
                    s.stratified_of(&strata, d, 0)
                })
                .collect::<Vec<_>>()
        };
        let a = points(3, 7, 0);
        let mut cells: Vec<u32> = a.iter().map(|p| (p.y * 4.0) as u32 * 4 + (p.x * 4.0) as u32).collect();
        cells.sort_unstable();
        assert_eq!(cells, (0..16).collect::<Vec<_>>());
        assert_eq!(a, points(3, 7, 0), "the same pixel and sample give the same numbers");
        assert_ne!(a, points(3, 7, 1), "dimensions are decorrelated");
        assert_ne!(a, points(4, 7, 0), "pixels are decorrelated");
        // A skipped dimension leaves the next one's numbers as they were.
        let mut drawn = Sampler::new(0, 3, 7, Strata::new(side, 1));
        let mut skipped = Sampler::new(0, 3, 7, Strata::new(side, 1));
        drawn.start(5);
        skipped.start(5);
        drawn.next_2d();
        skipped.skip_2d();
        assert_eq!(drawn.next_2d(), skipped.next_2d());
    }

    #[test]
    fn several_points_per_eye_sample_share_one_finer_grid() {
        let (side, r) = (3, 2);
        let mut s = Sampler::new(0, 5, 1, Strata::new(side, 1));
        let finer = Strata::new(side, r);
        let mut cells = Vec::new();
        for k in 0..side * side {
            s.start(k);
            for j in 0..r * r {
                let p = s.stratified_of(&finer, 4, j) * (side * r) as f32;
                cells.push(p.y as u32 * side * r + p.x as u32);
            }
        }
        cells.sort_unstable();
        assert_eq!(cells, (0..36).collect::<Vec<_>>());
    }

    #[test]
    fn concentric_map_fills_the_unit_disk() {
        for (u, r) in [(Vec2::new(1.0, 0.5), 1.0), (Vec2::new(0.5, 0.0), 1.0), (Vec2::new(0.75, 0.5), 0.5)] {
            assert!((concentric_disk(u).length() - r).abs() < 1e-6, "{u}");
        }
        assert_eq!(concentric_disk(Vec2::splat(0.5)), Vec2::ZERO);
    }

    #[test]
    fn seeds_draw_different_numbers_and_each_the_same_every_time() {
        let draw = |seed| {
            let mut s = Sampler::new(seed, 3, 4, Strata::new(2, 1));
            s.start(1);
            (s.next_2d(), s.next_2d())
        };
        assert_eq!(draw(0), draw(0));
        assert_eq!(draw(7), draw(7));
        assert_ne!(draw(0), draw(1));
        assert_ne!(draw(1), draw(7));
    }
}
