//! The safe wrapper over `embree3-sys`: the only module of ray2 with `unsafe` code.
//!
//! [`Device`] owns an `RTCDevice` and turns the errors Embree reports into [`Error`]s;
//! a [`SceneBuilder`] takes triangle meshes (shared buffers: Embree reads ray2's arrays) and user
//! geometries ([`UserGeometry`], called back from Embree's traversal) and commits to a
//! [`CommittedScene`], which is `Send + Sync` and answers [`Query`]s from any thread.
//! This module knows nothing of ray2's scene types: `accel/embree.rs` connects the two.

#![allow(unsafe_code)]

mod device;
mod scene;
mod user;

pub use device::{Device, Error};
pub use scene::{CommittedScene, Quality, RawHit, SceneBuilder};
pub use user::UserGeometry;

/// A ray as Embree sees it: `org + t·dir`, `t ∈ [tnear, tfar]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query {
    pub org: [f32; 3],
    pub dir: [f32; 3],
    pub tnear: f32,
    pub tfar: f32,
}

/// The Embree version ray2 was built against.
pub const VERSION: &str = embree3_sys::VERSION;

#[cfg(test)]
mod tests;
