//! ray2's integration tests, in one binary so Embree links once.

mod bad_input;
mod bvh_file;
mod cli;
// The real Slurm cluster's tests: named so that they sort before the heavy modules (libtest
// starts tests in name order), and their half minute of waiting on Slurm overlaps those
// tests' work instead of ending the run alone (timestamps before the rename: its last
// ~40 s ran beside the tiles tests only).
mod cluster;
mod conformance;
mod conformance2018;
mod crossval;
mod demo_refs;
mod extensions;
mod glossy;
mod hardening;
mod mesh_paths;
mod scene_loading;
mod support;
mod textures;
mod tiles;
