//! Acceleration structures: the closest hit and any-hit queries over a scene's geometry.
//!
//! ```xml
//! <accelStruct type="Bvh"/>   <!-- or NaiveAccelStruct, Embree -->
//! ```
//! `Bvh` is ray2's own 8-wide hierarchy (binned SAH or Morton codes, by the build
//! quality), `NaiveAccelStruct` the linear scan that
//! serves as the test oracle, `Embree` Intel Embree 3 (with the default `embree` cargo
//! feature). A scene that names none renders with [`AccelKind::DEFAULT`]. Accelerators
//! know geometry only, never shaders.

mod bvh;
mod footprint;
mod naive;
mod quality;
pub use bvh::{file as bvh_file, Bvh, MAX_PRIMITIVES};
pub use footprint::{estimate, fit, fit_in_turn, MIN_BYTES_PER_PRIMITIVE};
pub use naive::{slow_scan_warning, Naive};
pub use quality::{built_primitives, BuildMode, BuildQuality};

#[cfg(feature = "embree")]
mod embree;
#[cfg(feature = "embree")]
pub use self::embree::EmbreeAccel;

use crate::geometry::Geometry;
use crate::ray::{Hit, Ray};

/// Closest-hit and any-hit ray queries: Embree's two verbs.
pub trait Accel: Send + Sync {
    /// The closest hit with `t ∈ [ray.t_min, ray.t_max]`.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;
    /// Whether any hit exists with `t ∈ [ray.t_min, ray.t_max]`.
    fn occluded(&self, ray: &Ray) -> bool;
    /// [`Accel::intersect`] for each of `rays`, into `hits` (as long), with its answers
    /// (up to ties and rounding at box boundaries: [`crate::crossval::batch_report`]).
    /// Embree answers them as one ray stream per 64 rays (exactly `rtcIntersect1`'s
    /// answers), saving the per-call cost; the BVH in packets of up to 32 rays.
    fn intersect_all(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        for (ray, hit) in rays.iter().zip(hits) {
            *hit = self.intersect(ray);
        }
    }
    /// [`Accel::occluded`] for each of `rays`, into `blocked` (as long).
    fn occluded_all(&self, rays: &[Ray], blocked: &mut [bool]) {
        for (ray, b) in rays.iter().zip(blocked) {
            *b = self.occluded(ray);
        }
    }
    /// A problem found while tracing (for Embree: a device error or a callback that
    /// panicked), reported once the render is over.
    fn health(&self) -> Result<(), String> {
        Ok(())
    }
    /// Rays refused as invalid (not finite, or outside the accelerator's range) and
    /// answered as misses; only Embree needs this guard (its traversal asserts on them).
    fn rejected_rays(&self) -> u64 {
        0
    }
}

/// Which accelerator to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelKind {
    /// The format's `Bvh`: ray2's own bounding volume hierarchy.
    Bvh,
    /// `NaiveAccelStruct`: tests every primitive; the test oracle.
    Naive,
    /// Intel Embree 3 through FFI.
    Embree,
}

impl AccelKind {
    /// What renders a scene that names no `<accelStruct>`: Embree when it is built in (the
    /// product is Embree-backed; the `embree` feature off swaps in the in-house BVH).
    pub const DEFAULT: AccelKind = if cfg!(feature = "embree") { AccelKind::Embree } else { AccelKind::Bvh };

    /// The most primitives a scene's own `<accelStruct type="NaiveAccelStruct">` is obeyed
    /// for: the scan tests every primitive per ray, so above this a render takes minutes
    /// instead of a fraction of a second (a student's scene: 110 s against 0.11 s).
    pub const NAIVE_OBEYED_UP_TO: usize = 4096;

    /// What renders a scene that asks for `scene` (its `<accelStruct>`, if any) over
    /// `primitives`, when the command line asks for `forced` (which always wins): the
    /// scene's choice, except a naive scan over more than [`Self::NAIVE_OBEYED_UP_TO`]
    /// primitives, which gets [`Self::DEFAULT`] and the warning returned.
    pub fn choose(
        forced: Option<AccelKind>,
        scene: Option<AccelKind>,
        primitives: usize,
    ) -> (AccelKind, Option<String>) {
        match (forced, scene) {
            (Some(kind), _) => (kind, None),
            (None, Some(AccelKind::Naive)) if primitives > Self::NAIVE_OBEYED_UP_TO => {
                let warning = format!(
                    "the scene asks for NaiveAccelStruct over {primitives} primitives (more than {}): using {:?} instead (--accel naive forces the scan)",
                    Self::NAIVE_OBEYED_UP_TO,
                    Self::DEFAULT
                );
                (Self::DEFAULT, Some(warning))
            }
            (None, scene) => (scene.unwrap_or(Self::DEFAULT), None),
        }
    }

    /// The kind named by a scene's `type=` (case-insensitive) or the CLI's
    /// `bvh|naive|embree`.
    pub fn from_name(name: &str) -> Option<AccelKind> {
        match name.to_ascii_lowercase().as_str() {
            "bvh" => Some(AccelKind::Bvh),
            "naive" | "naiveaccelstruct" => Some(AccelKind::Naive),
            "embree" => Some(AccelKind::Embree),
            _ => None,
        }
    }
}

/// Why an accelerator could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("this ray2 was built without the `embree` feature; use --accel bvh or naive")]
    EmbreeNotBuilt,
    #[error("{0}")]
    Embree(String),
    #[error("{0}")]
    TooLarge(String),
    #[error("{0}")]
    OutOfMemory(String),
}

/// One of the built-in accelerators. Dispatched by `match`, so a renderer generic over
/// [`Accel`] inlines the query wrappers (a `dyn Accel` call per ray showed in the dragon's
/// render time, see BENCHMARKS.md).
pub enum AnyAccel {
    Bvh(Bvh),
    Naive(Naive),
    #[cfg(feature = "embree")]
    Embree(EmbreeAccel),
}

impl AnyAccel {
    /// The most memory Embree held for the structure and its build, in bytes (`None` for
    /// the in-house accelerators, whose memory is the process's own).
    pub fn embree_memory(&self) -> Option<u64> {
        match self {
            #[cfg(feature = "embree")]
            AnyAccel::Embree(a) => Some(a.memory_peak()),
            _ => None,
        }
    }
}

/// `$call` on the accelerator inside `$any`, bound to `$a`, whichever kind it is.
macro_rules! dispatch {
    ($any:expr, $a:ident => $call:expr) => {
        match $any {
            AnyAccel::Bvh($a) => $call,
            AnyAccel::Naive($a) => $call,
            #[cfg(feature = "embree")]
            AnyAccel::Embree($a) => $call,
        }
    };
}

impl Accel for AnyAccel {
    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        dispatch!(self, a => a.intersect(ray))
    }

    #[inline]
    fn occluded(&self, ray: &Ray) -> bool {
        dispatch!(self, a => a.occluded(ray))
    }

    fn intersect_all(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        dispatch!(self, a => a.intersect_all(rays, hits))
    }

    fn occluded_all(&self, rays: &[Ray], blocked: &mut [bool]) {
        dispatch!(self, a => a.occluded_all(rays, blocked))
    }

    fn health(&self) -> Result<(), String> {
        dispatch!(self, a => a.health())
    }

    fn rejected_rays(&self) -> u64 {
        dispatch!(self, a => a.rejected_rays())
    }
}

/// Builds the accelerator `kind` over `geometry`, with at most `threads` build threads and
/// the full build quality.
pub fn build(kind: AccelKind, geometry: &Geometry, threads: Option<usize>) -> Result<AnyAccel, BuildError> {
    build_with_mode(kind, geometry, threads, BuildQuality::Full.into())
}

/// [`build`] in build mode `mode` (Embree's quality and layout; the other accelerators have
/// one of each). Embree's allocations stop (its build fails cleanly) at the memory
/// [`budget`](crate::memory::budget).
pub fn build_with_mode(
    kind: AccelKind,
    geometry: &Geometry,
    threads: Option<usize>,
    mode: BuildMode,
) -> Result<AnyAccel, BuildError> {
    match kind {
        AccelKind::Naive => {
            Ok(AnyAccel::Naive(Naive::new(geometry.clone()).map_err(BuildError::OutOfMemory)?))
        }
        AccelKind::Bvh => match quality::built_primitives(geometry) {
            n if n > MAX_PRIMITIVES as u64 => Err(BuildError::TooLarge(format!(
                "{n} primitives are more than the in-house BVH holds ({MAX_PRIMITIVES})"
            ))),
            _ => Ok(AnyAccel::Bvh(Bvh::new(geometry, mode).map_err(BuildError::OutOfMemory)?)),
        },
        #[cfg(feature = "embree")]
        AccelKind::Embree => {
            Ok(AnyAccel::Embree(EmbreeAccel::new(geometry, threads, mode).map_err(|e| {
                if e.code == "RTC_ERROR_OUT_OF_MEMORY" {
                    let budget = crate::memory::size(crate::memory::budget());
                    BuildError::TooLarge(format!("Embree's build ran out of memory ({budget} available)"))
                } else {
                    BuildError::Embree(e.to_string())
                }
            })?))
        }
        #[cfg(not(feature = "embree"))]
        AccelKind::Embree => {
            let _ = (threads, mode); // only Embree's build takes a thread count and a mode
            Err(BuildError::EmbreeNotBuilt)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::AccelKind::{self, Naive};

    #[test]
    fn a_scene_gets_its_naive_scan_only_when_small() {
        let limit = AccelKind::NAIVE_OBEYED_UP_TO;
        assert_eq!(AccelKind::choose(None, Some(Naive), limit), (Naive, None));
        let (kind, warning) = AccelKind::choose(None, Some(Naive), limit + 1);
        assert_eq!(kind, AccelKind::DEFAULT);
        assert!(warning.unwrap().contains("asks for NaiveAccelStruct over 4097 primitives"));
        assert_eq!(
            AccelKind::choose(Some(Naive), Some(Naive), 1 << 20),
            (Naive, None),
            "--accel naive forces it"
        );
        assert_eq!(AccelKind::choose(None, None, 1 << 20), (AccelKind::DEFAULT, None));
        assert_eq!(AccelKind::choose(None, Some(AccelKind::Bvh), 1 << 20), (AccelKind::Bvh, None));
    }
}
