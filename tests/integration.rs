//! ray2's integration tests, in one binary so Embree links once.

mod bad_input;
mod cli;
mod conformance;
mod conformance2018;
mod crossval;
mod demo_refs;
mod extensions;
mod glossy;
mod hardening;
mod mesh_paths;
mod scene_loading;
mod slurm;
mod support;
mod textures;
mod tiles;
