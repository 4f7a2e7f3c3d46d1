//! Hostile input of every kind ends in one clean line and the right exit code: extreme
//! but finite numbers, degenerate cameras, broken mesh attributes, absurd image headers,
//! `ref` bombs, files that are not regular files, command-line extremes, write failures
//! and signals.

use crate::bad_input::{fails_with, fails_with_args};
use crate::scene_loading::scene_with;
use crate::support::{ray2_bin, run_within, scratch, truncated_while_mapped};
use std::path::Path;
use std::process::Output;
use std::time::Duration;

/// A scene with `camera` as its camera element and one sphere.
fn with_camera(camera: &str) -> String {
    format!("<scene>\n{camera}\n<image>4 4</image>\n<surface type=\"Sphere\"/>\n</scene>")
}

/// Runs `ray2 ARGS` in `dir` (at most a minute: a hang fails the test).
fn ray2_in(dir: &Path, args: &[&str]) -> Output {
    let mut cmd = ray2_bin();
    cmd.args(args).current_dir(dir);
    run_within(cmd, Duration::from_secs(60))
}

/// Asserts `out` failed with `code` and exactly one line on stderr containing `expected`.
fn one_line_error(out: &Output, code: i32, expected: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr:?}");
    assert!(stderr.starts_with("ray2: error: "), "{stderr}");
    assert!(stderr.contains(expected), "expected {expected:?} in {stderr:?}");
}

#[test]
fn extreme_finite_numbers_are_refused_with_the_field() {
    let camera = |fields: &str| with_camera(&format!("<camera type=\"PerspectiveCamera\">{fields}</camera>"));
    fails_with(
        "huge-view-point",
        &camera("<viewPoint>1e30 0 0</viewPoint>"),
        "s.xml:2:34: <viewPoint> must be 3 numbers of magnitude at most 1e17, found \"1e30 0 0\"",
    );
    // A squared length that overflows made normalize() return NaN.
    fails_with(
        "overflowing-view-dir",
        &camera("<viewDir>3e38 3e38 0</viewDir>"),
        "<viewDir> must be 3 numbers of magnitude at most 1e17",
    );
    fails_with(
        "tiny-view-dir",
        &camera("<viewDir>1e-30 0 0</viewDir>"),
        "s.xml:2:1: the camera's viewDir is zero or too short to normalize",
    );
    fails_with(
        "huge-focus",
        &camera("<focusDistance>1e30</focusDistance>"),
        "<focusDistance> must be a positive number at most 1e17, found \"1e30\"",
    );
    fails_with(
        "huge-width",
        &camera("<viewWidth>3e38</viewWidth>"),
        "<viewWidth> must be a positive number at most 1e17",
    );
    fails_with(
        "huge-light",
        &scene_with("<light><position>0 -2e20 0</position></light>"),
        "<position> must be 3 numbers of magnitude at most 1e17, found \"0 -2e20 0\"",
    );
    fails_with(
        "tiny-light-direction",
        &scene_with("<light type=\"DirectionalLight\"><direction>1e-30 0 0</direction></light>"),
        "a DirectionalLight needs a non-zero <direction>",
    );
    // Each number is fine, the transformed sphere is not.
    fails_with(
        "transformed-too-far",
        &scene_with(
            "<surface type=\"Group\"><scale>1e10 1e10 1e10</scale>\
             <surface type=\"Sphere\"><center>1e10 0 0</center></surface></surface>",
        ),
        "beyond the ±1e17 that ray2 accepts (Embree's range)",
    );
}

#[test]
fn degenerate_parallel_cameras_are_refused() {
    // projNormal parallel to viewUp gave a NaN basis.
    fails_with(
        "parallel-proj-normal-along-up",
        &with_camera("<camera type=\"ParallelCamera\"><projNormal>0 3 0</projNormal></camera>"),
        "s.xml:2:1: the camera's viewUp is zero or parallel to its projNormal (or viewDir)",
    );
    fails_with(
        "parallel-tiny-view-dir",
        &with_camera("<camera type=\"ParallelCamera\"><viewDir>0 0 1e-30</viewDir></camera>"),
        "the camera's viewDir is zero or too short to normalize",
    );
}

#[test]
fn small_uniform_scales_are_valid_transforms() {
    // det = 1e-12: refused by the old absolute test, fine relative to the scale.
    let dir = scratch("hardening-small-scale");
    let scene = scene_with(
        "<surface type=\"Group\"><scale>1e-4 1e-4 1e-4</scale>\
         <surface type=\"Sphere\"><radius>1e4</radius></surface></surface><light><position>0 0 5</position></light>",
    );
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let out = ray2_in(&dir, &["render", "s.xml", "-q"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = ray2::image::read_png_rgb8(&dir.join("s.png")).unwrap();
    assert!(img.2.iter().any(|&b| b > 0), "the sphere is seen");
}

/// A scene with one mesh from `obj` (written beside it).
fn mesh_scene(test: &str, obj: &str) -> String {
    let dir = scratch(&format!("hardening-{test}-data"));
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    scene_with(&format!(
        "<surface type=\"Mesh\"><data>{}</data></surface><light><position>0 0 5</position></light>",
        dir.join("m.obj").display()
    ))
}

const TRIANGLE: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\n";

#[test]
fn broken_mesh_normals_and_uvs() {
    fails_with(
        "nan-normal",
        &mesh_scene("nan-normal", &format!("{TRIANGLE}vn nan 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n")),
        "m.obj: vertex 0: normal is not finite",
    );
    fails_with(
        "inf-uv",
        &mesh_scene("inf-uv", &format!("{TRIANGLE}vt 0 0\nvt inf 0\nvt 0 1\nf 1/1 2/2 3/3\n")),
        "m.obj: vertex 1: texture coordinate is not finite",
    );
    // Zero-length normals render (the face normal shades there), with a warning.
    let dir = scratch("hardening-zero-normals");
    let obj = format!("{TRIANGLE}vn 0 0 0\nvn 0 0 1\nvn 0 0 -1\nf 1//1 2//2 3//3\n");
    std::fs::write(dir.join("s.xml"), mesh_scene("zero-normals", &obj)).unwrap();
    let out = ray2_in(&dir, &["render", "s.xml", "-q"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("ray2: warning: ") && stderr.contains("1 of the vertex normals has zero length"),
        "{stderr}"
    );
}

/// A PNG signature and IHDR chunk claiming `w×h` at `depth` bits and `colour` type, then
/// an empty IDAT chunk.
fn png_header(w: u32, h: u32, depth: u8, colour: u8) -> Vec<u8> {
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut crc = flate2::Crc::new();
        crc.update(kind);
        crc.update(data);
        [&(data.len() as u32).to_be_bytes()[..], kind, data, &crc.sum().to_be_bytes()].concat()
    };
    let ihdr = [&w.to_be_bytes()[..], &h.to_be_bytes(), &[depth, colour, 0, 0, 0]].concat();
    [&b"\x89PNG\r\n\x1a\n"[..], &chunk(b"IHDR", &ihdr), &chunk(b"IDAT", &[])].concat()
}

/// A 1×1 EXR whose header is patched to claim `w×h` pixels (a few hundred bytes).
fn exr_claiming(dir: &Path, w: i32, h: i32) -> Vec<u8> {
    let small = dir.join("small.exr");
    ray2::image::Image::new(1, 1).save(&small).unwrap();
    let mut bytes = std::fs::read(&small).unwrap();
    for name in [&b"dataWindow\0box2i\0"[..], b"displayWindow\0box2i\0"] {
        let at = bytes.windows(name.len()).position(|w| w == name).expect("the attribute") + name.len() + 4;
        bytes[at + 8..at + 12].copy_from_slice(&(w - 1).to_le_bytes());
        bytes[at + 12..at + 16].copy_from_slice(&(h - 1).to_le_bytes());
    }
    bytes
}

#[test]
fn image_headers_are_checked_before_pixels_are_allocated() {
    let dir = scratch("hardening-images-data");
    let at = |f: &str| dir.join(f).display().to_string();
    // 20000×20000 16-bit RGBA: 3.2 GB of decoder buffer, refused from the header.
    std::fs::write(dir.join("deep.png"), png_header(20_000, 20_000, 16, 6)).unwrap();
    std::fs::write(dir.join("palette.png"), png_header(1 << 15, 1 << 14, 8, 3)).unwrap();
    // A 20 KB EXR claiming 40000×40000 allocated 19 GB and aborted.
    std::fs::write(dir.join("bomb.exr"), exr_claiming(&dir, 40_000, 40_000)).unwrap();
    std::fs::write(dir.join("zero.hdr"), b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n").unwrap();
    // Within the pixel limit, but far more pixels than a few hundred bytes can decode to.
    std::fs::write(dir.join("bomb.png"), png_header(16_384, 16_384, 8, 2)).unwrap();
    std::fs::write(dir.join("small-bomb.exr"), exr_claiming(&dir, 16_384, 16_384)).unwrap();
    let texture = |f: &str| {
        scene_with(&format!("<texture name=\"t\" type=\"ClampTexture\"><image>{}</image></texture>", at(f)))
    };
    let cubemap = |f: &str| scene_with(&format!("<cubemap><filename>{}</filename></cubemap>", at(f)));
    fails_with(
        "deep-png",
        &texture("deep.png"),
        "deep.png: 20000×20000 pixels is more than the 268435456 accepted",
    );
    fails_with(
        "palette-png",
        &texture("palette.png"),
        "palette.png: 32768×16384 pixels is more than the 268435456 accepted",
    );
    fails_with(
        "exr-bomb",
        &cubemap("bomb.exr"),
        "bomb.exr: 40000×40000 pixels is more than the 268435456 accepted",
    );
    fails_with("zero-hdr", &cubemap("zero.hdr"), "zero.hdr: 0×0 pixels: an image needs at least one");
    fails_with(
        "png-bomb",
        &texture("bomb.png"),
        "bomb.png: 45 bytes cannot hold the 805322752 bytes of pixels its header claims (at most 2048× expansion)",
    );
    fails_with(
        "exr-small-bomb",
        &cubemap("small-bomb.exr"),
        "bytes of pixels its header claims (at most 2048× expansion)",
    );
    let out = ray2_in(&dir, &["render", "-q", "/dev/null"]);
    one_line_error(&out, 2, "/dev/null: is a device, expected a regular file");
}

#[test]
fn convert_face_sizes_are_bounded() {
    let dir = scratch("hardening-convert");
    ray2::image::Image::new(8, 4).save(&dir.join("map.pfm")).unwrap();
    let out = ray2_in(&dir, &["convert", "map.pfm", "-o", "cross.pfm", "--face-size", "8192"]);
    one_line_error(
        &out,
        2,
        "faces of 8192 pixels make a 24576×32768 cross, more than the 268435456 pixels accepted",
    );
    assert!(!dir.join("cross.pfm").exists());
    let out = ray2_in(&dir, &["convert", "map.pfm", "-o", "cross.pfm", "--face-size", "4"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The output's name is checked before the map is even read.
    let out = ray2_in(&dir, &["convert", "missing.pfm", "-o", "cross.jpg", "--face-size", "2048"]);
    one_line_error(&out, 2, "unknown output format \"jpg\"");
}

/// `levels` groups, each holding two refs to the one before; level 0 holds `leaf`.
fn ref_bomb(leaf: &str, levels: usize) -> String {
    let mut s = format!("<surface type=\"Group\" name=\"g0\">{leaf}</surface>\n");
    for k in 1..levels {
        let prev = k - 1;
        s.push_str(&format!(
            "<surface type=\"Group\" name=\"g{k}\"><surface ref=\"g{prev}\"/><surface ref=\"g{prev}\"/></surface>\n"
        ));
    }
    scene_with(&s)
}

#[test]
fn ref_bombs_stop_at_the_memory_budget() {
    // 2⁴⁰ instances of a 1000-triangle mesh: each instance costs its memory and that of one
    // primitive of an acceleration structure, so the 1 GB budget stops them early.
    let dir = scratch("hardening-bomb-data");
    let mut obj = String::new();
    for k in 0..1000 {
        obj.push_str(&format!("v {k} 0 0\nv {k} 1 0\nv {k} 0 1\nf -3 -2 -1\n"));
    }
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    let mesh = format!("<surface type=\"Mesh\"><data>{}</data></surface>", dir.join("m.obj").display());
    fails_with_args(
        "instance-bomb",
        &ref_bomb(&mesh, 40),
        &["--memory", "1G"],
        "the scene's surfaces and the least acceleration structure over them need more than the",
    );
}

/// Renders `dir/s.xml` under `ulimit -v kib`, checks it fails with exit `code` and one line
/// on stderr, and returns that line.
fn render_under_address_limit(dir: &std::path::Path, kib: usize, code: i32) -> String {
    let bin = env!("CARGO_BIN_EXE_ray2");
    let mut cmd = std::process::Command::new("sh");
    cmd.args(["-c", &format!("ulimit -v {kib} && exec {bin} render s.xml -q")]).current_dir(dir);
    let out = run_within(cmd, Duration::from_secs(120));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr
}

#[test]
fn a_sphere_bomb_under_a_memory_limit_ends_in_a_clean_error() {
    // Spheres take memory: under `ulimit -v` the loader's buffers fail to grow (cleanly,
    // try_reserve) or the limit stops it; either way one line and exit 2, never an abort.
    let dir = scratch("hardening-sphere-bomb");
    std::fs::write(dir.join("s.xml"), ref_bomb("<surface type=\"Sphere\"/>", 40)).unwrap();
    let stderr = render_under_address_limit(&dir, 4_000_000, 2);
    assert!(
        stderr.contains("out of memory: the scene's surfaces do not fit")
            || stderr
                .contains("the scene's surfaces and the least acceleration structure over them need more"),
        "{stderr}"
    );
}

#[test]
fn a_loader_thread_the_machine_cannot_start_is_a_retryable_failure() {
    // Under an address-space limit below the loader's stack reservation the thread cannot
    // start: the machine failed, not the scene, so exit 1 (worth retrying), one line.
    let dir = scratch("hardening-loader-thread");
    std::fs::write(dir.join("s.xml"), "<scene><surface type=\"Sphere\"/></scene>").unwrap();
    let stderr = render_under_address_limit(&dir, ray2::scene::LOADER_STACK / 1024, 1);
    assert!(stderr.contains("s.xml: cannot start the loader thread"), "{stderr}");
    assert!(!dir.join("s.png").exists());
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_before_opening() {
    let dir = scratch("hardening-special-files");
    let mkfifo = |name: &str| {
        let status = std::process::Command::new("mkfifo").arg(dir.join(name)).status().unwrap();
        assert!(status.success());
    };
    mkfifo("fifo.xml");
    mkfifo("pipe.ply");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.obj")).unwrap();
    std::os::unix::fs::symlink("/dev/urandom", dir.join("noise.png")).unwrap();
    std::fs::create_dir(dir.join("folder.hdr")).unwrap();
    // A FIFO blocks forever when opened for reading: it must be refused from its metadata.
    one_line_error(
        &ray2_in(&dir, &["render", "fifo.xml"]),
        2,
        "fifo.xml: is a FIFO, expected a regular file",
    );
    let cases = [
        (
            "<surface type=\"Mesh\"><data>pipe.ply</data></surface>",
            "pipe.ply: is a FIFO, expected a regular file",
        ),
        (
            "<surface type=\"Mesh\"><data>zero.obj</data></surface>",
            "zero.obj: is a device, expected a regular file",
        ),
        (
            "<texture name=\"t\" type=\"RepeatTexture\"><image>noise.png</image></texture>",
            "noise.png: is a device, expected a regular file",
        ),
        ("<cubemap><filename>folder.hdr</filename></cubemap>", "folder.hdr: is a directory, expected a file"),
    ];
    for (body, expected) in cases {
        std::fs::write(dir.join("s.xml"), scene_with(body)).unwrap();
        one_line_error(&ray2_in(&dir, &["render", "s.xml", "-q"]), 2, expected);
    }
}

#[test]
fn command_line_extremes_are_usage_errors() {
    let dir = scratch("hardening-cli");
    std::fs::write(dir.join("s.xml"), scene_with("<surface type=\"Sphere\"/>")).unwrap();
    std::fs::write(dir.join("empty.xml"), scene_with("")).unwrap();
    let run = |args: &[&str]| ray2_in(&dir, args);
    one_line_error(&run(&["render", "s.xml", "--threads", "5000"]), 2, "5000 is not in 1..=1024");
    one_line_error(
        &run(&["crossval", "s.xml", "--rays", "1000000000"]),
        2,
        "1000000000 is not in 1..=100000000",
    );
    one_line_error(&run(&["bench", "s.xml", "--repeats", "0"]), 2, "0 is not in 1..=1000");
    // Scenes with nothing to trace (bench used to panic on the empty bounds).
    one_line_error(&run(&["bench", "empty.xml"]), 2, "empty.xml: the scene has no surfaces to trace");
    one_line_error(&run(&["crossval", "empty.xml"]), 2, "empty.xml: the scene has no surfaces to trace");
    // clap's own errors, in the one-line form.
    one_line_error(
        &run(&["render"]),
        2,
        "ray2: error: the following required arguments were not provided: <SCENE> (see ray2 --help)",
    );
    one_line_error(&run(&["frobnicate"]), 2, "unrecognized subcommand 'frobnicate'");
    let help = run(&["render", "--help"]);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).lines().count() > 5, "--help is unchanged");
}

#[test]
fn the_output_path_is_checked_before_rendering() {
    // A render that would take hours: refused at once for its output name.
    let dir = scratch("hardening-output-first");
    let huge = "<scene><camera type=\"PerspectiveCamera\"/><image>16384 16384</image>\
                <samples>65536</samples><surface type=\"Sphere\"/></scene>";
    std::fs::write(dir.join("s.xml"), huge).unwrap();
    let out = ray2_in(&dir, &["render", "s.xml", "-o", "out.jpg"]);
    one_line_error(&out, 2, "out.jpg: unknown output format \"jpg\"");
    let out = ray2_in(&dir, &["render", "s.xml", "-o", "nowhere/out.png"]);
    one_line_error(&out, 2, "nowhere/out.png: the output folder does not exist");
    // A directory, a FIFO (as a device would be) and a folder this process cannot create
    // files in (/proc/self refuses even root), refused by the dry run and the render alike.
    std::fs::create_dir(dir.join("folder.png")).unwrap();
    let fifo = std::process::Command::new("mkfifo").arg(dir.join("fifo.exr")).status().unwrap();
    assert!(fifo.success());
    for dry in [true, false] {
        let run = |output: &str| {
            let mut args = vec!["render", "s.xml", "-o", output];
            args.extend(dry.then_some("--dry-run"));
            ray2_in(&dir, &args)
        };
        one_line_error(&run("folder.png"), 2, "folder.png: is a directory, expected a file to write");
        one_line_error(
            &run("fifo.exr"),
            2,
            "fifo.exr: is a FIFO, not a regular file: ray2 replaces only regular files",
        );
        one_line_error(&run("/proc/self/out.pfm"), 2, "cannot create files in the output folder /proc/self");
    }
    assert!(dir.join("folder.png").is_dir());
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(dir.join("fifo.exr")).unwrap().file_type().is_fifo());
    // A symlink is replaced by the image, as before.
    std::os::unix::fs::symlink("elsewhere.png", dir.join("link.png")).unwrap();
    std::fs::write(
        dir.join("small.xml"),
        "<scene><camera type=\"PerspectiveCamera\"/><image>2 2</image></scene>",
    )
    .unwrap();
    let out = ray2_in(&dir, &["render", "small.xml", "-o", "link.png", "-q"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::symlink_metadata(dir.join("link.png")).unwrap().file_type().is_file());
}

#[test]
fn a_failed_write_is_an_io_failure_not_bad_input() {
    // A file-size limit makes the write fail (EFBIG, as a full disk would): exit 1, which
    // a farm may retry; no temporary file is left behind.
    let dir = scratch("hardening-write-failure");
    let scene = "<scene><camera type=\"PerspectiveCamera\"/><image>64 64</image></scene>";
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let bin = env!("CARGO_BIN_EXE_ray2");
    let mut cmd = std::process::Command::new("sh");
    cmd.args(["-c", &format!("trap '' XFSZ; ulimit -f 8 && exec {bin} render s.xml -o out.pfm -q")])
        .current_dir(&dir);
    let out = run_within(cmd, Duration::from_secs(60));
    one_line_error(&out, 1, "out.pfm: File too large");
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(files, vec![std::ffi::OsString::from("s.xml")]);
}

#[test]
fn echoed_values_are_one_short_line() {
    let long = "G".repeat(500);
    fails_with(
        "long-type",
        &scene_with(&format!("<shader type=\"{long}\"/>")),
        &format!("unknown shader type \"{}…\" (expected one of", "G".repeat(40)),
    );
    // A newline and a terminal escape in a value are escaped, not echoed raw.
    fails_with(
        "escape-in-value",
        &scene_with("<surface type=\"Sphere\"><radius>\u{1b}[2J\n7</radius></surface>"),
        "<radius> must be a positive number at most 1e17, found \"\\u{1b}[2J\\n7\"",
    );
}

#[test]
fn a_value_ref_in_the_wrong_field_names_the_use() {
    fails_with(
        "value-ref",
        &scene_with(
            "<surface type=\"Sphere\"><radius name=\"r\">2</radius></surface>\n\
             <surface type=\"Sphere\">  <center ref=\"r\"/></surface>",
        ),
        "s.xml:5:26: <center> must be 3 numbers of magnitude at most 1e17, found \"2\" (the value of \"r\")",
    );
}

/// Starts `ray2 render` in `dir`, waits until `ready` holds for the folder (or the process
/// ends), sends `signal`, and returns the exit code.
fn signal_during(dir: &Path, args: &[&str], ready: impl Fn(&[String]) -> bool, signal: &str) -> Option<i32> {
    let mut child = ray2_bin().args(args).current_dir(dir).spawn().unwrap();
    let start = std::time::Instant::now();
    loop {
        let names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        if ready(&names) || child.try_wait().unwrap().is_some() {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "never got ready");
        std::thread::sleep(Duration::from_millis(2));
    }
    // The shell's own kill (no procps needed).
    let kill = format!("kill {signal} {}", child.id());
    let status = std::process::Command::new("sh").args(["-c", &kill]).status().unwrap();
    assert!(status.success());
    child.wait().unwrap().code()
}

#[test]
fn signals_while_writing_leave_no_temporary_file() {
    let dir = scratch("hardening-signals");
    // Nothing to trace: the time goes into writing 8192×8192 pixels of PNG.
    let scene = "<scene><camera type=\"PerspectiveCamera\"/><image>8192 8192</image>\
                 <backColor>0.3 0.5 0.7</backColor></scene>";
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let writing = |names: &[String]| names.iter().any(|n| n.starts_with(".ray2-"));
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        assert_eq!(signal_during(&dir, &["render", "s.xml", "-q"], writing, signal), Some(code), "{signal}");
        let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(files, vec![std::ffi::OsString::from("s.xml")], "{signal}");
    }
}

#[test]
fn extreme_microfacet_roughness_renders_as_its_limits() {
    // A 2018 MicrofacetBSDF in the studio map under MIS and the path tracer: α = 10⁻³⁰
    // underflowed α² (NaN pixels), α = 10³⁰ overflowed GGX's D. Each now renders finitely,
    // and exactly as the smooth (10⁻⁶) or flat (10⁴) limit it lies beyond.
    let dir = scratch("hardening-microfacet-extremes");
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/colorful_studio_2k.hdr");
    assert!(map.is_file(), "{}: run scripts/fetch-assets", map.display());
    let render = |integrator: &str, disttype: u32, alpha: &str| {
        let scene = format!(
            "<scene><samples>2</samples><integrator type=\"{integrator}\"/>\
             <camera type=\"PerspectiveCamera\"><viewPoint>0 0.6 5</viewPoint><viewDir>0 -0.1 -1</viewDir>\
             <projDistance>2</projDistance><viewWidth>1.6</viewWidth><viewHeight>0.9</viewHeight></camera>\
             <image>32 18</image><environment type=\"Cubemap\"><filename>{}</filename></environment>\
             <bsdf name=\"m\" type=\"MicrofacetBSDF\"><roughness>{alpha}</roughness><disttype>{disttype}</disttype></bsdf>\
             <surface type=\"Sphere\"><bsdf ref=\"m\"/></surface></scene>",
            map.display()
        );
        std::fs::write(dir.join("s.xml"), scene).unwrap();
        let out = ray2_in(&dir, &["render", "s.xml", "-o", "out.pfm", "-q"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success() && stderr.is_empty(), "{integrator} {disttype} α {alpha}: {stderr}");
        std::fs::read(dir.join("out.pfm")).unwrap()
    };
    for integrator in ["MISIntegrator", "PathTracer"] {
        for disttype in [0, 1] {
            assert!(render(integrator, disttype, "1e-30") == render(integrator, disttype, "1e-6"));
            assert!(render(integrator, disttype, "1e30") == render(integrator, disttype, "1e4"));
        }
    }
}

#[test]
fn a_naive_scan_that_would_take_long_says_so_first() {
    // A sphere mesh of some 4,000 triangles and 1024² pixels of 4 samples: half a minute of
    // scanning at the least, announced with its estimate before the (dry) run starts.
    let dir = scratch("hardening-naive-estimate");
    let sphere = crate::support::conformance_dir().join("meshes/sphere.obj");
    let scene = format!(
        "<scene><camera type=\"PerspectiveCamera\"/><image>1024 1024</image>\
         <surface type=\"Mesh\"><data>{}</data></surface></scene>",
        sphere.display()
    );
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let out = ray2_in(
        &dir,
        &["render", "s.xml", "--accel", "naive", "--samples", "4", "--threads", "2", "--dry-run"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("s.xml: the naive scan tests every ray against all")
            && stderr.contains("its 4194304 camera rays alone take about")
            && stderr.contains("on 2 threads"),
        "{stderr}"
    );
    // The same scene through the BVH says nothing.
    let out = ray2_in(&dir, &["render", "s.xml", "--dry-run"]);
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn merge_finds_holes_before_taking_the_claimed_image_memory() {
    // One tile of a part claiming a 16384² display window (the 2²⁸ pixels accepted): the
    // whole image would take 3 GB (and its coverage map 1 GB more), beyond a 2 GB address
    // limit; its holes are told from the parts' windows first.
    let dir = scratch("hardening-merge-claimed-window");
    let window = ray2::region::Region::tile(0, 16384, 16384, 16384).unwrap();
    let info = ray2::image::PartInfo {
        scene: "0".repeat(64),
        samples: 1,
        version: ray2::VERSION.into(),
        tile: Some((0, 16384)),
        width: 16384,
        height: 16384,
    };
    let image = ray2::image::Image::new(window.width(), window.height());
    ray2::image::write_part(&dir.join("t0.exr"), &image, window, &info).unwrap();
    let bin = env!("CARGO_BIN_EXE_ray2");
    let mut cmd = std::process::Command::new("sh");
    cmd.args(["-c", &format!("ulimit -v 2000000 && exec {bin} merge t0.exr -o m.exr")]).current_dir(&dir);
    let out = run_within(cmd, Duration::from_secs(60));
    one_line_error(&out, 2, "missing tiles 1-16383 of 16384");
}

/// A mesh file of `n`² vertices and twice as many triangles (about `n`² × 40 bytes), as
/// OBJ or ASCII PLY.
fn grid_mesh(n: usize, ply: bool) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::new();
    if ply {
        let faces = 2 * (n - 1) * (n - 1);
        let header = format!(
            "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {faces}\nproperty list uchar int vertex_indices\nend_header\n",
            n * n
        );
        out.extend_from_slice(header.as_bytes());
    }
    for i in 0..n * n {
        let v = if ply { "" } else { "v " };
        writeln!(out, "{v}{} {} 0.5", (i % n) as f32 / n as f32, (i / n) as f32 / n as f32).unwrap();
    }
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let k = y * n + x;
            let (a, b, c, d) = (k, k + 1, k + n, k + n + 1);
            if ply {
                writeln!(out, "3 {a} {b} {d}\n3 {a} {d} {c}").unwrap();
            } else {
                writeln!(out, "f {} {} {}\nf {} {} {}", a + 1, b + 1, d + 1, a + 1, d + 1, c + 1).unwrap();
            }
        }
    }
    out
}

#[test]
fn a_mesh_file_truncated_while_it_loads_ends_in_one_line() {
    // Another process truncates the mesh file as soon as ray2 has it mapped (seen in
    // /proc/PID/maps): the parse reads past the new end, which ended the run with SIGBUS.
    // Now: one line naming the file, exit 1 (the input changed under the run); or, when the
    // parse won the race, a render of what it read. Never a signal.
    let dir = scratch("hardening-truncated-mesh");
    for name in ["m.obj", "m.ply"] {
        let mesh = dir.join(name);
        let scene = format!(
            "<scene><camera type=\"PerspectiveCamera\"/><image>8 8</image>\
             <surface type=\"Mesh\"><data>{name}</data></surface></scene>"
        );
        std::fs::write(dir.join("s.xml"), scene).unwrap();
        let mut faulted = 0;
        for _ in 0..3 {
            std::fs::write(&mesh, grid_mesh(1200, name.ends_with(".ply"))).unwrap();
            faulted +=
                usize::from(truncated_while_mapped(&dir, &["render", "s.xml", "-o", "out.png", "-q"], name));
        }
        assert!(faulted > 0, "{name}: the truncation never met the parse");
    }
}
