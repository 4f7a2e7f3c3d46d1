//! What an acceleration structure will take in memory, and the build mode chosen so that it
//! fits the memory budget.
//!
//! The estimates are peak bytes per built primitive (a mesh shared by instances counted
//! once, see `quality::built_primitives`), build temporaries included and the mesh arrays
//! (which Embree shares and the BVH only reads) excluded, measured on the merged-dragon
//! meshes (BENCHMARKS.md, "Huge meshes"): Embree's from its memory monitor, the BVH's from
//! the process's peak resident memory less the scene's.

use super::quality::{built_primitives, BuildMode, BuildQuality};
use super::{AccelKind, BuildError};
use crate::geometry::Geometry;
use crate::memory::size;

/// Peak bytes per built primitive of Embree's structure and build in `mode`.
pub fn embree_bytes_per_primitive(mode: BuildMode) -> u64 {
    match (mode.quality, mode.compact) {
        (BuildQuality::Fast, false) => 110,
        (BuildQuality::Fast, true) => 64,
        (BuildQuality::Full, false) => 104,
        (BuildQuality::Full, true) => 44,
    }
}

/// Peak bytes per built primitive of the in-house BVH's structure and build in `mode`.
pub fn bvh_bytes_per_primitive(mode: BuildMode) -> u64 {
    match (mode.quality, mode.compact) {
        (BuildQuality::Fast, false) => 100,
        (BuildQuality::Fast, true) => MIN_BYTES_PER_PRIMITIVE,
        (BuildQuality::Full, false) => 104,
        (BuildQuality::Full, true) => 72,
    }
}

/// The least any accelerator takes per built primitive (the BVH's lean form, fast build:
/// 13.4 measured on the 16 merged dragons and 14.8 on the 256, the whole process's peak
/// less the mesh's 18.1, at e44bfb7; 16.4 on the 256 with the SAH treelets' byte a
/// primitive, at 650d57d), what the loader counts for every primitive against
/// the memory budget.
pub const MIN_BYTES_PER_PRIMITIVE: u64 = 22;

/// Bytes per built primitive that stay once the structure is built (its build's
/// temporaries freed): what it holds while another is built beside it (`crossval`).
/// Measured (`cargo bench --bench footprint`) as resident memory after each build less
/// before it, on the 16 merged dragons (13.9 M triangles, `scripts/merge-dragons.py`;
/// Embree's compact figure is its memory monitor's, which counts its whole allocation),
/// rounded up; never above the peak. The BVH's fuller Morton nodes of e44bfb7 keep less
/// than these (fast 62, fast compact 9.4 bytes a primitive measured): they stay as a margin
/// for the largest meshes, whose build plan grows with them.
pub fn resident_bytes_per_primitive(kind: AccelKind, mode: BuildMode) -> u64 {
    match (kind, mode.quality, mode.compact) {
        (AccelKind::Naive, ..) => NAIVE_BYTES_PER_PRIMITIVE,
        (AccelKind::Embree, BuildQuality::Fast, false) => 97,
        (AccelKind::Embree, BuildQuality::Fast, true) => 62,
        (AccelKind::Embree, BuildQuality::Full, false) => 104,
        (AccelKind::Embree, BuildQuality::Full, true) => 43,
        (AccelKind::Bvh, BuildQuality::Fast, false) => 72,
        (AccelKind::Bvh, BuildQuality::Fast, true) => 14,
        (AccelKind::Bvh, BuildQuality::Full, false) => 76,
        (AccelKind::Bvh, BuildQuality::Full, true) => 14,
    }
}

/// The naive scan's copy of every triangle's corners (its only memory, built and kept).
const NAIVE_BYTES_PER_PRIMITIVE: u64 = 36;

/// The estimated peak of building `kind` over `geometry` in `mode`, in bytes.
pub fn estimate(kind: AccelKind, mode: BuildMode, geometry: &Geometry) -> u64 {
    let per = match kind {
        AccelKind::Embree => embree_bytes_per_primitive(mode),
        AccelKind::Bvh => bvh_bytes_per_primitive(mode),
        AccelKind::Naive => NAIVE_BYTES_PER_PRIMITIVE,
    };
    built_primitives(geometry).saturating_mul(per).saturating_add(fixed(kind, geometry))
}

/// What `kind` keeps over `geometry` once built in `mode`, in bytes.
fn resident(kind: AccelKind, mode: BuildMode, geometry: &Geometry) -> u64 {
    let per = resident_bytes_per_primitive(kind, mode);
    built_primitives(geometry).saturating_mul(per).saturating_add(fixed(kind, geometry))
}

/// What Embree's allocator takes beyond its bytes per primitive: its blocks, up to
/// [`EMBREE_BLOCKS`], 40 bytes a primitive below that (Embree's memory monitor, compact
/// full build: the dragon, 871 k triangles, 64 MB, 27 MB above 43 bytes a primitive; the
/// 16 merged dragons 42.6 bytes a primitive in all).
fn fixed(kind: AccelKind, geometry: &Geometry) -> u64 {
    match kind {
        AccelKind::Embree => EMBREE_BLOCKS.min(built_primitives(geometry).saturating_mul(40)),
        _ => 0,
    }
}

const EMBREE_BLOCKS: u64 = 32 << 20;

/// The build mode for `kind` over `geometry` with `budget` bytes of memory to spare
/// ([`fit_in_turn`] for one structure).
pub fn fit(
    kind: AccelKind,
    preferred: BuildMode,
    geometry: &Geometry,
    budget: u64,
) -> Result<BuildMode, BuildError> {
    Ok(fit_in_turn(&[kind], preferred, geometry, budget)?[0].1)
}

/// The modes to build `kinds` in over `geometry`, one after another, each kept while the
/// next is built (`crossval`), with `budget` bytes to spare; returned in build order.
///
/// Each structure may be built in `preferred`, the compact layout at the same quality, or
/// the leanest build: Embree's compact full build (the medium build's temporary memory is
/// far below the Morton build's), the BVH's compact fast build (no primitive references, no
/// binary tree). A build at step `i` needs what the structures before it keep plus its own
/// peak, and what it keeps must leave the later steps room for their leanest builds. The
/// structures are built in the order that needs least (largest peak over what is kept
/// first, which is optimal for such a sequence), each in the first mode whose need fits
/// comfortably (within 2/3 of the budget, leaving a third for the render or the rays, other
/// processes and the estimates' error), else its leanest. When even the leanest builds
/// cannot be had in turn, nothing is built: the error names the need and the budget.
pub fn fit_in_turn(
    kinds: &[AccelKind],
    preferred: BuildMode,
    geometry: &Geometry,
    budget: u64,
) -> Result<Vec<(AccelKind, BuildMode)>, BuildError> {
    let candidates = |kind: AccelKind| -> Vec<BuildMode> {
        let leanest = match kind {
            AccelKind::Naive => return vec![preferred],
            AccelKind::Embree => BuildQuality::Full,
            AccelKind::Bvh => BuildQuality::Fast,
        };
        vec![
            preferred,
            BuildMode { compact: true, ..preferred },
            BuildMode { quality: leanest, compact: true },
        ]
    };
    let leanest = |kind: AccelKind| *candidates(kind).last().expect("at least one candidate");
    let peak = |kind: AccelKind, mode| estimate(kind, mode, geometry);
    let kept = |kind: AccelKind, mode| resident(kind, mode, geometry);
    let mut order = kinds.to_vec();
    order.sort_by_key(|&k| std::cmp::Reverse(peak(k, leanest(k)).saturating_sub(kept(k, leanest(k)))));
    // What steps `i..` need above what the steps before `i` keep, in their leanest modes.
    let need_from = |i: usize| {
        let mut held = 0u64;
        let mut most = 0u64;
        for &k in &order[i..] {
            most = most.max(held.saturating_add(peak(k, leanest(k))));
            held = held.saturating_add(kept(k, leanest(k)));
        }
        most
    };
    let needed = need_from(0);
    if needed > budget {
        let what = match kinds {
            [_] => "the acceleration structure".to_string(),
            _ => format!(
                "the acceleration structures ({}, built one after the other)",
                order.iter().map(|k| format!("{k:?}")).collect::<Vec<_>>().join(", ")
            ),
        };
        return Err(BuildError::TooLarge(format!(
            "{what} over {} primitives need{} about {}, more than the {} of memory available",
            built_primitives(geometry),
            if kinds.len() == 1 { "s" } else { "" },
            size(needed),
            size(budget)
        )));
    }
    let comfortable = budget / 3 * 2;
    let mut held = 0u64;
    let mut plan = Vec::with_capacity(order.len());
    for (i, &kind) in order.iter().enumerate() {
        let later = need_from(i + 1);
        let need = |m| held.saturating_add(peak(kind, m).max(kept(kind, m).saturating_add(later)));
        let mode = candidates(kind).into_iter().find(|&m| need(m) <= comfortable).unwrap_or(leanest(kind));
        held = held.saturating_add(kept(kind, mode));
        plan.push((kind, mode));
    }
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{cuboid_mesh, Shape};
    use crate::math::Vec3;

    #[test]
    fn the_mode_steps_down_to_fit_and_refuses_what_cannot() {
        let cube = cuboid_mesh(Vec3::ZERO, Vec3::ONE).unwrap(); // 12 triangles
        let geometry = Geometry { shapes: vec![Shape::Mesh(cube)] };
        let fast = BuildMode::from(BuildQuality::Fast);
        let per = |m: BuildMode| estimate(AccelKind::Embree, m, &geometry);
        let embree = |budget| fit(AccelKind::Embree, fast, &geometry, budget);
        assert_eq!(embree(1 << 30).unwrap(), fast);
        let compact = BuildMode { compact: true, ..fast };
        assert_eq!(embree(per(compact) * 3 / 2 + 6).unwrap(), compact);
        let leanest = BuildMode { quality: BuildQuality::Full, compact: true };
        assert_eq!(embree(per(leanest) * 3 / 2 + 6).unwrap(), leanest);
        assert_eq!(embree(per(leanest)).unwrap(), leanest);
        let e = embree(per(leanest) - 1).unwrap_err().to_string();
        assert!(
            e.contains("over 12 primitives needs about 1 MB, more than the 1 MB of memory available"),
            "{e}"
        );
        assert!(fit(
            AccelKind::Bvh,
            fast,
            &geometry,
            12 * bvh_bytes_per_primitive(BuildMode { compact: true, ..fast }) - 1
        )
        .is_err());
        assert_eq!(fit(AccelKind::Bvh, fast, &geometry, 1 << 30).unwrap(), fast);
    }

    #[test]
    fn structures_built_in_turn_fit_together_or_are_refused_before_building() {
        use AccelKind::{Bvh, Embree};
        let cube = cuboid_mesh(Vec3::ZERO, Vec3::ONE).unwrap();
        let geometry = Geometry { shapes: vec![Shape::Mesh(cube); 1 << 13] };
        let n = built_primitives(&geometry); // 12 · 2¹³ = 98,304
        let full = BuildMode::from(BuildQuality::Full);
        let compact = |quality| BuildMode { quality, compact: true };
        // Roomy: as asked, in the given order when it needs no less.
        let roomy = fit_in_turn(&[Embree, Bvh], full, &geometry, 1 << 40).unwrap();
        assert_eq!(roomy.iter().map(|p| p.1).collect::<Vec<_>>(), vec![full, full]);
        // The leanest forms, the BVH first (it keeps 14 of its 22 peak bytes a primitive,
        // Embree 43 of 44, and its blocks, 40): BVH peak 22, then 14 + Embree's 44 + 40 = 98
        // bytes a primitive.
        let lean = n * 98;
        let plan = fit_in_turn(&[Embree, Bvh], full, &geometry, lean).unwrap();
        assert_eq!(plan, vec![(Bvh, compact(BuildQuality::Fast)), (Embree, compact(BuildQuality::Full))]);
        let e = fit_in_turn(&[Embree, Bvh], full, &geometry, lean - 1).unwrap_err().to_string();
        let said = format!(
            "the acceleration structures (Bvh, Embree, built one after the other) over {n} primitives need about 10 MB, more than the 10 MB of memory available"
        );
        assert_eq!(e, said);
        // In between, the first keeps room for the second's leanest build.
        let between = n * 190;
        let plan = fit_in_turn(&[Embree, Bvh], full, &geometry, between).unwrap();
        for (i, &(kind, mode)) in plan.iter().enumerate() {
            let held: u64 = plan[..i].iter().map(|&(k, m)| resident(k, m, &geometry)).sum();
            assert!(held + estimate(kind, mode, &geometry) <= between, "{plan:?}");
        }
    }
}
