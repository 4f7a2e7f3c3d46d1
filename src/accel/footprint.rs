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
        (BuildQuality::Full, true) => MIN_BYTES_PER_PRIMITIVE,
    }
}

/// Peak bytes per built primitive of the in-house BVH's structure and build in `mode`.
pub fn bvh_bytes_per_primitive(mode: BuildMode) -> u64 {
    match (mode.quality, mode.compact) {
        (BuildQuality::Fast, false) => 100,
        (BuildQuality::Fast, true) => 44,
        (BuildQuality::Full, false) => 104,
        (BuildQuality::Full, true) => 100,
    }
}

/// The least any accelerator takes per built primitive (Embree's compact full build), what
/// the loader counts for every primitive against the memory budget.
pub const MIN_BYTES_PER_PRIMITIVE: u64 = 44;

/// The estimated peak of building `kind` over `geometry` in `mode`, in bytes.
pub fn estimate(kind: AccelKind, mode: BuildMode, geometry: &Geometry) -> u64 {
    let per = match kind {
        AccelKind::Embree => embree_bytes_per_primitive(mode),
        AccelKind::Bvh => bvh_bytes_per_primitive(mode),
        AccelKind::Naive => 0,
    };
    built_primitives(geometry).saturating_mul(per)
}

/// The build mode for `kind` over `geometry` with `budget` bytes of memory to spare:
/// `preferred` when its estimate fits comfortably (within 2/3 of the budget, leaving a third
/// for the render, other processes and the estimate's error), else the compact layout at
/// the same quality, else the leanest build, when that fits the budget at all: Embree's
/// compact full build (the medium build's temporary memory is far below the Morton
/// build's), the BVH's compact fast build (no primitive references, no binary tree). A
/// structure that cannot fit is refused before anything is built, naming its estimate and
/// the budget.
pub fn fit(
    kind: AccelKind,
    preferred: BuildMode,
    geometry: &Geometry,
    budget: u64,
) -> Result<BuildMode, BuildError> {
    // The leanest build: Embree's compact SAH build, the BVH's compact Morton build.
    let leanest = match kind {
        AccelKind::Embree => BuildQuality::Full,
        _ => BuildQuality::Fast,
    };
    let candidates: &[BuildMode] = match kind {
        AccelKind::Naive => &[preferred],
        _ => &[
            preferred,
            BuildMode { compact: true, ..preferred },
            BuildMode { quality: leanest, compact: true },
        ],
    };
    let comfortable = budget / 3 * 2;
    if let Some(&mode) = candidates.iter().find(|&&m| estimate(kind, m, geometry) <= comfortable) {
        return Ok(mode);
    }
    let leanest = *candidates.last().expect("at least one candidate");
    let needed = estimate(kind, leanest, geometry);
    if needed <= budget {
        return Ok(leanest);
    }
    Err(BuildError::TooLarge(format!(
        "the acceleration structure over {} primitives needs about {}, more than the {} of memory available",
        built_primitives(geometry),
        size(needed),
        size(budget)
    )))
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
        let per = |m: BuildMode| 12 * embree_bytes_per_primitive(m);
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
}
