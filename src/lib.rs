//! ray2: a Whitted-style CPU ray tracer for the Ray2 scene format of a university graphics
//! course, backed by Intel Embree 3.
//!
//! The pipeline: [`scene::Scene::load`] reads the XML and its mesh, texture and
//! environment files into plain data; [`accel::build`] builds an accelerator over its
//! geometry (Embree, the in-house BVH or the naive oracle, in a build mode that fits the
//! memory budget); [`render::render`] traces every pixel in parallel and shades with the
//! shaders of [`shader`]; [`image::Image::save`] writes PNG, OpenEXR or PFM, and
//! [`merge`] assembles the parts of a tiled render.
//!
//! Two rules keep the modules apart: accelerators know geometry only, and shaders never
//! trace rays. `unsafe` code lives only in [`embree`] (and the `embree3-sys` crate), in
//! [`mapped`] (memory-mapped input), in the in-house BVH's cache hint (one prefetch
//! intrinsic) and in one `_exit` call of the binary's signal thread.

#![deny(unsafe_code)]

pub mod accel;
pub mod bench;
pub mod camera;
pub mod crossval;
#[cfg(feature = "embree")]
pub mod embree;
pub mod environment;
pub mod geometry;
pub mod image;
pub mod input;
pub mod light;
pub mod mapped;
pub mod math;
pub mod memory;
pub mod merge;
pub mod prefetch;
pub mod ray;
pub mod region;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod shader;
pub mod texture;

/// The version line of `ray2 --version`: ray2's version and the Embree it was built with.
/// `message` on one line: control characters (newlines, terminal escapes) escaped, as
/// every error line is written.
pub fn one_line(message: &str) -> String {
    message
        .chars()
        .map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() })
        .collect()
}

pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (", env!("RAY2_EMBREE_VERSION"), ")");
