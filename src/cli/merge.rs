//! `ray2 merge`: the parts of a render assembled, or the list of the missing ones.

use super::{bad_input, save_failure, Failure};
use clap::Args;
use ray2::image::read_part;
use ray2::merge;
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The parts.
    #[arg(required = true)]
    pub(crate) parts: Vec<PathBuf>,
    /// The merged image (.png, .exr or .pfm).
    #[arg(short, long, required_unless_present = "missing")]
    pub(crate) output: Option<PathBuf>,
    /// Print the missing tile indices in Slurm's --array syntax (nothing when complete).
    #[arg(long, conflicts_with = "output")]
    pub(crate) missing: bool,
}

pub(crate) fn merge(args: MergeArgs) -> Result<(), Failure> {
    if let Some(out) = &args.output {
        ray2::image::check_output(out).map_err(bad_input)?;
    }
    let mut parts = Vec::new();
    for path in &args.parts {
        parts.push((path.clone(), read_part(path).map_err(bad_input)?));
    }
    if args.missing {
        let Some(count) = merge::check_same_render(&parts).map_err(bad_input)? else {
            return Err(bad_input("--missing needs tiles (parts made by render --tile)"));
        };
        let missing = merge::missing_tiles(&parts, count);
        if !missing.is_empty() {
            println!("{}", merge::array_syntax(&missing));
        }
        return Ok(());
    }
    let image = merge::merge(&parts).map_err(bad_input)?;
    image.save(args.output.as_deref().expect("clap requires -o without --missing")).map_err(save_failure)
}
