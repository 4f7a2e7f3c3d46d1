//! Parts of a render (`--tile`, `--crop`) merge into exactly the whole render, and
//! `ray2 merge` refuses what does not fit.

use crate::support::{conformance_dir, ray2_bin, scratch};
use std::path::Path;
use std::process::Output;

fn ray2(dir: &Path, args: &[&str]) -> Output {
    ray2_bin().args(args).current_dir(dir).output().unwrap()
}

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The pixel bits of an EXR file.
fn bits(path: &Path) -> Vec<u32> {
    let img = ray2::image::parse_exr(&std::fs::read(path).unwrap()).unwrap();
    img.pixels.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect()
}

/// Renders `scene` whole and as `n` tiles (alternating 1 and 2 threads), merges the tiles,
/// and checks the merged EXR and PNG equal the whole render bit for bit.
fn tiles_merge_exactly(scene: &Path, n: u32, dir: &Path) {
    let scene = scene.display().to_string();
    ok(ray2(dir, &["render", &scene, "-q", "-o", "whole.exr"]));
    ok(ray2(dir, &["render", &scene, "-q", "-o", "whole.png"]));
    let mut parts = Vec::new();
    for i in 0..n {
        let name = format!("part-{i}.exr");
        let threads = if i % 2 == 0 { "1" } else { "2" };
        ok(ray2(
            dir,
            &["render", &scene, "-q", "--tile", &format!("{i}/{n}"), "--threads", threads, "-o", &name],
        ));
        parts.push(name);
    }
    let merge = |out: &str| {
        let mut args = vec!["merge", "-o", out];
        args.extend(parts.iter().map(String::as_str));
        ok(ray2(dir, &args));
    };
    merge("merged.exr");
    merge("merged.png");
    assert!(bits(&dir.join("merged.exr")) == bits(&dir.join("whole.exr")), "{scene}: merged floats differ");
    let png = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert!(png("merged.png") == png("whole.png"), "{scene}: merged PNG differs");
}

#[test]
fn seven_tiles_merge_bit_identically() {
    let dir = scratch("tiles-conformance");
    // Glass and nested groups; then supersampling, soft shadows and a lens (random numbers).
    tiles_merge_exactly(&conformance_dir().join("scenes/ray2/groups.xml"), 7, &dir);
    let soft = "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 1 4</viewPoint><viewDir>0 -0.2 -1</viewDir>\
                <aperture>0.2</aperture><focusDistance>4</focusDistance></camera><image>40 31</image><samples>4</samples>\
                <light type=\"RectangleLight\"><position>0 3 0</position><normalDir>0 -1 0</normalDir></light>\
                <surface type=\"Sphere\"/><surface type=\"Box\"><minPt>-3 -1.5 -3</minPt><maxPt>3 -1 3</maxPt></surface></scene>";
    std::fs::write(dir.join("soft.xml"), soft).unwrap();
    tiles_merge_exactly(&dir.join("soft.xml"), 7, &dir);
    // A 2018 scene: light sampling of rectangle lights that are geometry too.
    let ls = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance2018/data/scenes/lightSampling");
    tiles_merge_exactly(&ls.join("two-boxes-4lights.xml"), 7, &dir);
}

/// A mesh with more triangles than the image has camera rays gets Embree's fast build
/// (chosen from the whole image, so every tile gets it too): its tiles still merge exactly.
#[test]
fn tiles_of_a_fast_built_scene_merge_bit_identically() {
    let dir = scratch("tiles-fast-build");
    std::fs::write(dir.join("bunny.xml"), crate::support::bunny10k_scene(60, 50)).unwrap();
    let stats = String::from_utf8_lossy(&ok(ray2(&dir, &["render", "bunny.xml", "-o", "stats.png"])).stderr)
        .into_owned();
    assert_eq!(stats.contains(", Embree fast build,"), cfg!(feature = "embree"), "{stats}");
    tiles_merge_exactly(&dir.join("bunny.xml"), 5, &dir);
}

/// Crops at offsets off the image's 32-pixel tiles, traced through the in-house BVH (whose
/// packets take a row of a whole tile at a time), merge into exactly the whole render: a
/// folded mesh seen head-on, every other camera ray through a vertex its faces share.
#[test]
fn crops_through_the_bvh_merge_bit_identically() {
    let dir = scratch("tiles-bvh-crops");
    let (w, h) = (48, 40);
    let mut obj = String::new();
    for j in 0..=h {
        for i in 0..=w {
            obj += &format!("v {i} {j} {}\n", f64::from((i * 7 + j * 3) % 5) * 0.25);
        }
    }
    let at = |i: u32, j: u32| j * (w + 1) + i + 1;
    for (i, j) in (0..h).flat_map(|j| (0..w).map(move |i| (i, j))) {
        let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        obj += &format!("f {a} {b} {c}\nf {a} {c} {d}\n");
    }
    std::fs::write(dir.join("fold.obj"), obj).unwrap();
    let scene = format!(
        "<scene><camera type=\"ParallelCamera\"><viewPoint>{} {} 5</viewPoint><viewDir>0 0 -1</viewDir>\
         <viewWidth>{w}</viewWidth><viewHeight>{h}</viewHeight></camera><image>{} {}</image>\
         <light><position>10 30 20</position></light><light><position>40 5 10</position></light>\
         <surface type=\"Mesh\"><data>fold.obj</data></surface></scene>",
        w / 2,
        h / 2,
        2 * w,
        2 * h
    );
    std::fs::write(dir.join("fold.xml"), scene).unwrap();
    let render = |extra: &[&str], out: &str| {
        ok(ray2(&dir, &[&["render", "fold.xml", "-q", "--accel", "bvh", "-o", out][..], extra].concat()))
    };
    render(&[], "whole.exr");
    let crops = ["0,5,0,80", "5,53,0,33", "5,53,33,80", "53,96,0,80"];
    for (k, crop) in crops.iter().enumerate() {
        render(&["--crop", crop], &format!("crop-{k}.exr"));
    }
    ok(ray2(&dir, &["merge", "-o", "merged.exr", "crop-0.exr", "crop-1.exr", "crop-2.exr", "crop-3.exr"]));
    assert!(bits(&dir.join("merged.exr")) == bits(&dir.join("whole.exr")), "merged floats differ");
}

#[test]
fn merge_refuses_holes_overlaps_and_other_renders() {
    let dir = scratch("tiles-refusals");
    let scene =
        "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 0 5</viewPoint></camera><image>8 8</image>\
                 <surface type=\"Sphere\"/><light><position>0 0 5</position></light></scene>";
    std::fs::write(dir.join("a.xml"), scene).unwrap();
    std::fs::write(dir.join("b.xml"), scene.replace("0 0 5</position>", "1 0 5</position>")).unwrap();
    for i in [0, 1, 2, 4, 6] {
        ok(ray2(&dir, &["render", "a.xml", "-q", "--tile", &format!("{i}/7"), "-o", &format!("t{i}.exr")]));
    }
    ok(ray2(&dir, &["render", "b.xml", "-q", "--tile", "3/7", "-o", "other.exr"]));
    ok(ray2(&dir, &["render", "a.xml", "-q", "--crop", "0,8,0,4", "-o", "top.exr"]));
    ok(ray2(&dir, &["render", "a.xml", "-q", "--crop", "2,3,3,8", "-o", "strip.exr"]));
    let tiles = ["t0.exr", "t1.exr", "t2.exr", "t4.exr", "t6.exr"];
    let fails = |args: &[&str], expected: &str| {
        let out = ray2(&dir, args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim(), format!("ray2: error: {expected}"));
        assert!(!dir.join("m.png").exists());
    };
    let with = |extra: &[&'static str]| [&["merge", "-o", "m.png"][..], &tiles, extra].concat();
    fails(&with(&[]), "missing tiles 3,5 of 7");
    fails(&with(&["other.exr"]), "other.exr: a part of another render than t0.exr (its scene differs)");
    fails(&["merge", "-o", "m.png", "top.exr", "strip.exr"], "strip.exr overlaps top.exr (pixel 2, 3)");
    fails(&["merge", "-o", "m.png", "top.exr"], "32 pixels are covered by no part");
    let before = std::fs::read(dir.join("t1.exr")).unwrap();
    fails(&[&["merge", "-o", "./t1.exr"][..], &tiles].concat(), "-o t1.exr is one of the parts to merge");
    assert_eq!(std::fs::read(dir.join("t1.exr")).unwrap(), before, "the part is untouched");
    // The retry list, in Slurm's --array syntax; nothing once complete.
    let missing = ok(ray2(&dir, &[&["merge", "--missing"][..], &tiles].concat()));
    assert_eq!(String::from_utf8_lossy(&missing.stdout), "3,5\n");
    for i in [3, 5] {
        ok(ray2(&dir, &["render", "a.xml", "-q", "--tile", &format!("{i}/7"), "-o", &format!("t{i}.exr")]));
    }
    let all: Vec<String> = (0..7).map(|i| format!("t{i}.exr")).collect();
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    let missing = ok(ray2(&dir, &[&["merge", "--missing"][..], &all].concat()));
    assert_eq!(missing.stdout, b"");
    ok(ray2(&dir, &[&["merge", "-o", "m.png"][..], &all].concat()));
}

/// A scratch folder `test` holding `s.xml`: one sphere in a `size`×`size` image.
fn sphere_scene(test: &str, size: u32) -> std::path::PathBuf {
    let dir = scratch(test);
    let scene = format!(
        "<scene><camera type=\"PerspectiveCamera\"/><image>{size} {size}</image><surface type=\"Sphere\"/></scene>"
    );
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    dir
}

#[test]
fn part_options_are_checked_before_rendering() {
    let dir = sphere_scene("tiles-options", 8);
    let fails = |args: &[&str], env: Option<&str>, expected: &str| {
        let mut cmd = ray2_bin();
        cmd.args(args).current_dir(&dir);
        if let Some(v) = env {
            cmd.env("SLURM_CPUS_PER_TASK", v);
        }
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected) && stderr.lines().count() == 1, "{expected:?} in {stderr:?}");
        assert!(stderr.len() < 300, "{stderr}");
    };
    let long = "7".repeat(5000);
    let cut = format!("'{}…'", "7".repeat(40));
    let cases: [(&[&str], Option<&str>, &str); 8] = [
        (&["--tile", "1/3", "-o", "p.png"], None, "p.png: a part (--tile, --crop) is written as OpenEXR"),
        (
            &["--tile", "3/3", "-o", "p.exr"],
            None,
            "invalid value '3/3' for '--tile <I/N>': expected I/N with 0 ≤ I < N",
        ),
        // Echoed values are cut to 40 characters, once.
        (
            &["--tile", &long, "-o", "p.exr"],
            None,
            &format!("invalid value {cut} for '--tile <I/N>': expected I/N"),
        ),
        (&[&format!("--{long}")], None, &format!("unexpected argument '--{}…' found", "7".repeat(38))),
        (&["-q"], Some(&long), &format!("SLURM_CPUS_PER_TASK=\"{}…\" is not", "7".repeat(40))),
        (&["--tile", "0/9", "-o", "p.exr"], None, "s.xml: 9 tiles are more than the image's 8 rows"),
        (&["--crop", "0,9,0,1", "-o", "p.exr"], None, "is not a non-empty region of the 8×8 image"),
        (&["-q"], Some("0"), "SLURM_CPUS_PER_TASK=\"0\" is not a thread count from 1 to 1024"),
    ];
    for (args, env, expected) in cases {
        fails(&[&["render", "s.xml"][..], args].concat(), env, expected);
    }
    // A dry run checks as a render does, says what it would render, and writes nothing.
    let out = ok(ray2(&dir, &["render", "s.xml", "--dry-run", "--tile", "1/2", "-o", "p.exr"]));
    let said = String::from_utf8_lossy(&out.stdout);
    let (what, memory) = said.split_once(", memory about ").expect("a memory estimate");
    assert_eq!(what, "s.xml: 8×8 pixels, rows 4..8 and columns 0..8, 1 primitives, 1 samples per pixel");
    // The loaded process (some MB), a structure of one sphere (under 1 MB), 64 MB more.
    let (mb, rest) = memory.split_once(" MB (").expect("in MB");
    assert!((64..1024).contains(&mb.parse::<u64>().unwrap()), "{said}");
    assert_eq!(rest, "1 MB of it the acceleration structure)\n");
    assert!(!dir.join("p.exr").exists());
    let out =
        ray2_bin().args(["render", "s.xml", "-q"]).env("SLURM_CPUS_PER_TASK", "1").current_dir(&dir).output();
    assert!(out.unwrap().status.success());
}

#[test]
fn without_a_terminal_progress_comes_as_lines() {
    let dir = sphere_scene("tiles-progress", 64);
    // Every finished tile may print (the default is at most one line every 5 s).
    let out =
        ray2_bin().args(["render", "s.xml"]).env("RAY2_PROGRESS_SECONDS", "0").current_dir(&dir).output();
    let out = ok(out.unwrap());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("ray2: progress ")).collect();
    assert!(!lines.is_empty() && lines.iter().all(|l| l.ends_with('%')), "{stderr}");
    let quiet = ok(ray2(&dir, &["render", "s.xml", "-q"]));
    assert!(quiet.stderr.is_empty());
    // An interval that is no whole number of seconds is bad input, before any work.
    let mut cmd = ray2_bin();
    cmd.args(["render", "s.xml", "-o", "p.png"]).env("RAY2_PROGRESS_SECONDS", "2.5").current_dir(&dir);
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("RAY2_PROGRESS_SECONDS=\"2.5\" is not a whole number of seconds"), "{stderr}");
    assert!(stderr.lines().count() == 1 && !dir.join("p.png").exists(), "{stderr}");
}
