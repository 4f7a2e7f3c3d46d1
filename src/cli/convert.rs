//! `ray2 convert`: an equirectangular environment map as the course's 3×4 cubemap cross.

use super::{bad_input, save_failure, Failure};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct ConvertArgs {
    /// The equirectangular map (width = 2 × height).
    pub(crate) input: PathBuf,
    /// The cross to write (.pfm, or .exr).
    #[arg(short, long)]
    pub(crate) output: PathBuf,
    /// Pixels per cube face (default: a quarter of the map's width).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub(crate) face_size: Option<u32>,
}

pub(crate) fn convert(args: ConvertArgs) -> Result<(), Failure> {
    // The output's name and folder first: a large cross must not be built for nothing.
    ray2::image::check_output(&args.output).map_err(bad_input)?;
    let image = ray2::image::read_float_image(&args.input).map_err(bad_input)?;
    let face = args.face_size.unwrap_or((image.width / 4).max(1)) as usize;
    let cross = ray2::environment::Equirect { image, filter: ray2::texture::Filter::Bilinear }
        .to_cross(face)
        .and_then(|cross| cross.to_image())
        .map_err(bad_input)?;
    cross.save(&args.output).map_err(save_failure)
}
