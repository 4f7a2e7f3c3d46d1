//! Noise of glossy environment reflections against samples per pixel, with and without
//! environment importance sampling (MIS), measured as the relative RMSE against a
//! high-sample render of the same build. Usage:
//! `cargo bench --bench glossy_noise -- SCENE.xml [REFERENCE_SIDE] [OUT_DIR]`: renders the
//! reference with `REFERENCE_SIDE²` samples (default 64² = 4096) and MIS, then each
//! sample count from 1 to 1024 both ways, and prints a Markdown table (spp, rel. RMSE,
//! wall seconds). With `OUT_DIR`, it writes the 16-spp renders both ways, the BRDF-only
//! render that took as long as MIS at 16 spp, and the reference, as PNGs.

use ray2::accel::{self, AccelKind};
use ray2::image::Image;
use ray2::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Renders `scene` with `side²` samples, MIS on or off; the image and wall seconds.
fn render(scene: &Scene, accel: &dyn accel::Accel, side: u32, mis: bool) -> (Image, f64) {
    let mut s = scene.clone();
    s.samples = side;
    if !mis {
        s.env_sampling = None;
    }
    let t = Instant::now();
    let (image, _) = ray2::render::render(&s, accel, &|_| {}).expect("render");
    (image, t.elapsed().as_secs_f64())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: glossy_noise SCENE.xml [REFERENCE_SIDE] [OUT_DIR]");
        std::process::exit(2);
    };
    let reference_side: u32 = args.get(1).map_or(64, |s| s.parse().expect("a whole number"));
    let out = args.get(2).map(PathBuf::from);
    let scene = Scene::load(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.env_sampling.is_some(), "{path}: no importance-sampled environment");
    let accel = accel::build(AccelKind::DEFAULT, &scene.geometry, None).expect("accel");
    let (reference, t_ref) = render(&scene, &accel, reference_side, true);
    println!(
        "{}×{} pixels, reference {} spp with MIS in {t_ref:.1} s\n",
        scene.width,
        scene.height,
        reference_side * reference_side
    );
    println!("| spp | rel. RMSE, BRDF sampling | s | rel. RMSE, MIS | s |");
    println!("|---:|---:|---:|---:|---:|");
    let mut at16 = None;
    for side in [1, 2, 3, 4, 6, 8, 11, 16, 23, 32] {
        let (brdf, t_brdf) = render(&scene, &accel, side, false);
        let (mis, t_mis) = render(&scene, &accel, side, true);
        let (e_brdf, e_mis) = (brdf.relative_rmse(&reference), mis.relative_rmse(&reference));
        println!("| {} | {e_brdf:.3} | {t_brdf:.2} | {e_mis:.3} | {t_mis:.2} |", side * side);
        if side == 4 {
            at16 = Some((brdf, mis, t_mis));
        }
    }
    let (Some(dir), Some((brdf, mis, t_mis))) = (out, at16) else { return };
    // Equal time: the most BRDF-only samples per pixel that finish within MIS's 16-spp time.
    let mut side = 4;
    let mut equal_time = brdf.clone();
    loop {
        let (image, t) = render(&scene, &accel, side + 1, false);
        if t > t_mis {
            break;
        }
        (side, equal_time) = (side + 1, image);
    }
    println!(
        "\nequal time: BRDF sampling at {} spp took no longer than MIS at 16 spp ({t_mis:.2} s): rel. RMSE {:.3}",
        side * side,
        equal_time.relative_rmse(&reference)
    );
    std::fs::create_dir_all(&dir).expect("output folder");
    for (name, image) in [
        ("brdf-16spp", &brdf),
        ("mis-16spp", &mis),
        (&*format!("brdf-{}spp-equal-time", side * side), &equal_time),
        ("reference", &reference),
    ] {
        image.save(&dir.join(format!("{name}.png"))).expect("write");
    }
}
