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

/// Whether `a` and `b` name the same existing file (the same device and inode).
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => (x.dev(), x.ino()) == (y.dev(), y.ino()),
        _ => false,
    }
}

pub(crate) fn merge(args: MergeArgs) -> Result<(), Failure> {
    if let Some(out) = &args.output {
        ray2::image::check_output(out).map_err(bad_input)?;
    }
    let mut parts = Vec::new();
    for path in &args.parts {
        if args.output.as_deref().is_some_and(|out| same_file(out, path)) {
            return Err(bad_input(format!("-o {} is one of the parts to merge", path.display())));
        }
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
    let (image, non_finite) = merge::merge(&parts).map_err(bad_input)?;
    if non_finite > 0 {
        eprintln!("ray2: warning: {non_finite} pixels were NaN or infinite and were written as black");
    }
    image.save(args.output.as_deref().expect("clap requires -o without --missing")).map_err(save_failure)
}
