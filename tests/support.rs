//! Helpers shared by the integration tests.

use ray2::accel::{self, Accel, AccelKind};
use ray2::image::{read_png_rgb8, write_atomically, write_png, Image};
use ray2::region::Region;
use ray2::scene::Scene;
use std::path::{Path, PathBuf};

/// The conformance suite: `RAY2_CONFORMANCE`, else the copy vendored in
/// `tests/conformance` (its README gives the provenance). Missing data fails the test
/// loudly; it is never skipped.
pub fn conformance_dir() -> PathBuf {
    let dir = std::env::var_os("RAY2_CONFORMANCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance"));
    assert!(
        dir.join("scenes").is_dir(),
        "conformance data not found at {} (set RAY2_CONFORMANCE to the folder holding scenes/ and meshes/)",
        dir.display()
    );
    dir
}

/// The fast accelerators this build has, as `ray2 crossval` and `bench` list them:
/// Embree (with the `embree` feature) and the in-house BVH.
pub fn built_in() -> Vec<AccelKind> {
    let mut kinds = vec![AccelKind::Bvh];
    if cfg!(feature = "embree") {
        kinds.insert(0, AccelKind::Embree);
    }
    kinds
}

/// What `ray2 crossval` prints after "through " when the naive oracle joins.
pub fn crossval_line() -> String {
    let names: Vec<String> = built_in().iter().map(|k| format!("{k:?}")).collect();
    format!("through Naive, {}", names.join(", "))
}

/// A scene of the course's 10k-triangle bunny (vertex normals) alone, one point light,
/// rendered at `width` × `height`.
pub fn bunny10k_scene(width: u32, height: u32) -> String {
    let mesh = conformance_dir().join("meshes/ray2/bunny10k_norms.obj");
    format!(
        "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 0.1 0.4</viewPoint>\
         <viewDir>0 0 -1</viewDir><viewWidth>0.3</viewWidth><viewHeight>0.3</viewHeight></camera>\
         <image>{width} {height}</image><light><position>1 1 1</position></light>\
         <surface type=\"Mesh\"><data>{}</data></surface></scene>",
        mesh.display()
    )
}

/// Loads and renders a scene file with accelerator `kind`.
pub fn render_file(path: &Path, kind: AccelKind) -> Image {
    render_scene(&Scene::load(path).unwrap_or_else(|e| panic!("{e}")), kind)
}

/// Renders `scene` with accelerator `kind`, checking that every pixel is finite.
pub fn render_scene(scene: &Scene, kind: AccelKind) -> Image {
    let accel = accel::build(kind, &scene.geometry, None).unwrap_or_else(|e| panic!("{e}"));
    render_with(scene, &accel)
}

/// Renders `scene` through `accel` (built over its geometry), checking that every pixel
/// is finite and the structure healthy.
pub fn render_with(scene: &Scene, accel: &accel::AnyAccel) -> Image {
    render_region_with(scene, accel, Region::full(scene.width, scene.height))
}

/// [`render_with`] for the pixels of `region` only.
pub fn render_region_with(scene: &Scene, accel: &accel::AnyAccel, region: Region) -> Image {
    let (image, stats) = ray2::render::render_region(scene, accel, region, &|_| {}).unwrap();
    accel.health().unwrap();
    assert_eq!(stats.non_finite, 0, "{}: non-finite pixels", scene.path.display());
    image
}

/// A scratch folder under target/ for files a test writes.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The built `ray2` binary.
pub fn ray2_bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_ray2"))
}

/// Runs `cmd` to the end, failing the test if it takes longer than `limit` (a hang: an
/// input that blocks, or work that should have been refused before it started).
pub fn run_within(mut cmd: std::process::Command, limit: std::time::Duration) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{cmd:?} still running after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Share of pixels that must have every channel within one level of the reference.
const MIN_MATCHING: f64 = 0.995;

/// The fraction of pixels whose channels all differ by at most 1, and the diff image
/// (expected | |difference|·8 | actual) as 8-bit RGB rows.
fn compare(expected: &[u8], actual: &[u8], w: usize, h: usize) -> (f64, Vec<u8>) {
    let mut matching = 0;
    let mut side = Vec::with_capacity(w * h * 9);
    for y in 0..h {
        let row = |img: &[u8]| img[y * w * 3..(y + 1) * w * 3].to_vec();
        let (e, a) = (row(expected), row(actual));
        let diff: Vec<u8> =
            e.iter().zip(&a).map(|(x, y)| (x.abs_diff(*y) as u32 * 8).min(255) as u8).collect();
        matching += e
            .chunks(3)
            .zip(a.chunks(3))
            .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.abs_diff(*y) <= 1))
            .count();
        side.extend(e);
        side.extend(diff);
        side.extend(a);
    }
    (matching as f64 / (w * h) as f64, side)
}

/// Checks `image` against the reference PNG: it passes when at least 99.5 % of the
/// pixels have every channel within one level. On failure, expected | difference |
/// actual is written side by side as `target/tmp/<name>.png` for inspection.
pub fn check_against_reference(image: &Image, reference: &Path, name: &str) {
    check_part_against_reference(image, None, reference, name);
}

/// [`check_against_reference`] for an image of the reference's rows from `first_row`
/// (counted from the top) on, as [`ray2::render::render_region`] renders a band.
pub fn check_rows_against_reference(image: &Image, first_row: u32, reference: &Path, name: &str) {
    check_part_against_reference(image, Some(first_row), reference, name);
}

/// The check of `image` against the whole reference (`first_row` none: the sizes must be
/// equal) or against its rows from `first_row` on.
fn check_part_against_reference(image: &Image, first_row: Option<u32>, reference: &Path, name: &str) {
    let (w, full_h, mut expected) = read_png_rgb8(reference).unwrap_or_else(|e| panic!("{e}"));
    let h = image.height;
    match first_row {
        None => assert_eq!((image.width, h), (w, full_h), "{name}: size differs from the reference"),
        Some(y0) => {
            assert!(image.width == w && y0 + h <= full_h, "{name}: the rows are not the reference's");
            expected = expected[(y0 * w * 3) as usize..((y0 + h) * w * 3) as usize].to_vec();
        }
    }
    let actual = image.to_rgb8().unwrap();
    let (share, side) = compare(&expected, &actual, w as usize, h as usize);
    if share < MIN_MATCHING {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.png"));
        write_atomically(&out, |f| write_png(f, w * 3, h, &side)).unwrap();
        panic!(
            "{name}: only {:.3} % of pixels within one level of {} (need {:.1} %); see {}",
            share * 100.0,
            reference.display(),
            MIN_MATCHING * 100.0,
            out.display()
        );
    }
}

/// Runs `ray2 ARGS` in `dir` and truncates `file` (of `dir`) as soon as the process has it
/// mapped (seen in /proc/PID/maps). Whether the run met the truncation: true when it
/// ended in the one line of a file that shrank (exit 1), false when it finished first
/// (exit 0); any other end fails the test.
pub fn truncated_while_mapped(dir: &Path, args: &[&str], file: &str) -> bool {
    let path = dir.join(file);
    let mut child =
        ray2_bin().args(args).current_dir(dir).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let maps = format!("/proc/{}/maps", child.id());
    let start = std::time::Instant::now();
    while !std::fs::read_to_string(&maps).is_ok_and(|m| m.contains(&*path.to_string_lossy())) {
        if child.try_wait().unwrap().is_some() || start.elapsed() > std::time::Duration::from_secs(60) {
            break;
        }
    }
    std::fs::OpenOptions::new().write(true).open(&path).unwrap().set_len(100).unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => false,
        Some(1) => {
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            let line = format!("ray2: error: {file}: the file shrank while it was read");
            assert!(stderr.starts_with(&line), "{stderr}");
            true
        }
        code => panic!("{file}: ended by {:?}, code {code:?}: {stderr}", out.status),
    }
}
