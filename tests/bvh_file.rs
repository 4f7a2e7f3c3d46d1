//! `ray2 build` writes a scene's in-house BVH to a file that `render --bvh` maps instead
//! of building: the same image byte for byte, whole or in tiles; a truncated, corrupt,
//! forged, foreign or newer file is refused in one line (exit 2), and one that shrinks
//! while it is mapped ends the run in one line (exit 1).

use crate::support::{conformance_dir, ray2_bin, run_within, scratch, truncated_while_mapped};
use std::path::Path;
use std::process::Output;
use std::time::Duration;

/// Runs `ray2 ARGS` in `dir` (at most two minutes).
fn ray2(dir: &Path, args: &[&str]) -> Output {
    let mut cmd = ray2_bin();
    cmd.args(args).current_dir(dir);
    run_within(cmd, Duration::from_secs(120))
}

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// Asserts `out` failed with exit 2 and one line containing `expected`.
fn refused(out: &Output, expected: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(expected), "expected {expected:?} in {stderr:?}");
}

/// A scene with a mesh used twice (two instances of one bottom-level tree), a mesh used
/// once (the dragon, 871k triangles), a sphere and a box: every kind of leaf the file
/// holds. `size`² pixels.
fn scene(dir: &Path, name: &str, size: u32, light: &str) {
    let bunny = conformance_dir().join("meshes/ray2/bunny10k_norms.obj");
    let dragon = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/dragon_vrip.ply.gz");
    let text = format!(
        "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 1 6</viewPoint><viewDir>0 -0.15 -1</viewDir>\
         <projDistance>2</projDistance><viewWidth>1.6</viewWidth><viewHeight>1.6</viewHeight></camera>\
         <image>{size} {size}</image><light><position>{light}</position><intensity>40 40 40</intensity></light>\
         <surface type=\"Group\"><translate>-1 0 0</translate><scale>8 8 8</scale>\
           <surface type=\"Mesh\"><data>{b}</data></surface></surface>\
         <surface type=\"Group\"><translate>1 0 0</translate><scale>8 8 8</scale>\
           <surface type=\"Mesh\"><data>{b}</data></surface></surface>\
         <surface type=\"Group\"><translate>0 -0.8 -2</translate><scale>8 8 8</scale>\
           <surface type=\"Mesh\"><data>{d}</data></surface></surface>\
         <surface type=\"Sphere\"><center>0 0.3 1</center><radius>0.3</radius></surface>\
         <surface type=\"Box\"><minPt>-3 -0.8 -3</minPt><maxPt>3 -0.6 3</maxPt></surface></scene>",
        b = bunny.display(),
        d = dragon.display()
    );
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn a_bvh_file_renders_the_built_image_and_hostile_files_are_refused() {
    let dir = scratch("bvh-file");
    scene(&dir, "s.xml", 96, "4 6 6");
    for (file, extra) in
        [("s.bvh", None), ("compact.bvh", Some("--memory")), ("full.bvh", Some("--build-quality"))]
    {
        let mut args = vec!["build", "s.xml", "-o", file];
        match extra {
            // Tight enough for compact leaves, roomy enough to build at all.
            Some("--memory") => args.extend(["--memory", "140M"]),
            Some(flag) => args.extend([flag, "full"]),
            None => {}
        }
        let out = ok(ray2(&dir, &args));
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(said.contains(&format!("{file}: the BVH of s.xml over ")), "{said}");
        if extra == Some("--memory") {
            assert!(said.contains(", compact,"), "{said}");
        }
        // The image the build would have rendered, byte for byte, whole and in tiles.
        let built = format!("built-{file}.png");
        let mapped = format!("mapped-{file}.png");
        let mode: &[&str] = match extra {
            Some("--memory") => &["--memory", "140M"],
            Some(_) => &["--build-quality", "full"],
            None => &[],
        };
        ok(ray2(&dir, &[&["render", "s.xml", "-q", "--accel", "bvh", "-o", &built][..], mode].concat()));
        let out = ok(ray2(&dir, &["render", "s.xml", "--bvh", file, "-o", &mapped]));
        assert!(String::from_utf8_lossy(&out.stderr).contains(", from its BVH file |"));
        assert!(
            std::fs::read(dir.join(&built)).unwrap() == std::fs::read(dir.join(&mapped)).unwrap(),
            "{file}"
        );
    }
    for i in 0..3 {
        let part = format!("t{i}.exr");
        ok(ray2(
            &dir,
            &["render", "s.xml", "-q", "--bvh", "s.bvh", "--tile", &format!("{i}/3"), "-o", &part],
        ));
    }
    ok(ray2(&dir, &["merge", "t0.exr", "t1.exr", "t2.exr", "-o", "merged.png"]));
    // Cross-validated against the other accelerators as it is mapped.
    let out = ok(ray2(&dir, &["crossval", "s.xml", "--rays", "3000", "--bvh", "s.bvh"]));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("Bvh (fast build) from its BVH file"), "{said}");
    if cfg!(feature = "embree") {
        assert!(said.contains("Bvh (fast build) from its BVH file vs Embree: 0 mismatches"), "{said}");
    }
    // And measured as it is mapped (once: its build quality is the file's).
    let out = ok(ray2(&dir, &["bench", "s.xml", "--repeats", "1", "--bvh", "s.bvh"]));
    let said = String::from_utf8_lossy(&out.stdout);
    assert_eq!(said.matches("| Bvh (fast build) from its BVH file |").count(), 1, "{said}");
    assert!(!said.contains("| Bvh |"), "{said}");
    assert!(
        std::fs::read(dir.join("merged.png")).unwrap() == std::fs::read(dir.join("built-s.bvh.png")).unwrap()
    );

    let good = std::fs::read(dir.join("s.bvh")).unwrap();
    let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    let render = |file: &str| ray2(&dir, &["render", "s.xml", "-q", "--bvh", file, "-o", "x.png"]);
    // Truncated, corrupt, not a BVH file, of a newer format.
    write("half.bvh", &good[..good.len() / 2]);
    refused(&render("half.bvh"), "half.bvh: truncated or extended");
    let mut flipped = good.clone();
    flipped[good.len() - 100] ^= 1;
    write("flipped.bvh", &flipped);
    refused(&render("flipped.bvh"), "flipped.bvh: corrupt: its checksum does not match");
    refused(&render("s.xml"), "s.xml: not a ray2 BVH file");
    let mut newer = good.clone();
    newer[8..12].copy_from_slice(&99u32.to_le_bytes());
    write("newer.bvh", &newer);
    refused(&render("newer.bvh"), "newer.bvh: a BVH file of format version 99");
    // Forged: the top tree's root points past the nodes, with a checksum made to match.
    let u64_at = |b: &[u8], i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap()) as usize;
    let trees = u32::from_le_bytes(good[88..92].try_into().unwrap()) as usize;
    assert_eq!(trees, 2, "the bunny's tree, then the top level's");
    let mut forged = good.clone();
    let root = u64_at(&good, 128 + 32 * (trees - 1));
    let child = root + 6 * 8 * 4; // after the node's planes
    forged[child..child + 4].copy_from_slice(&0x3fff_ffffu32.to_le_bytes());
    let checksum = ray2::accel::bvh_file::checksum(&forged[128..]);
    forged[96..104].copy_from_slice(&checksum.to_le_bytes());
    write("forged.bvh", &forged);
    refused(&render("forged.bvh"), "forged.bvh: not a valid BVH of this scene: node 0 points past the nodes");
    // Built for another scene (the light moved), or the scene changed since: refused,
    // the dry run too.
    scene(&dir, "other.xml", 96, "4 6 5");
    refused(
        &ray2(&dir, &["render", "other.xml", "--dry-run", "--bvh", "s.bvh", "-o", "x.png"]),
        "s.bvh: built for another scene, or the scene or a file it reads has changed since",
    );
    ok(ray2(&dir, &["render", "s.xml", "--dry-run", "--bvh", "s.bvh", "-o", "x.png"]));
    // Not with another accelerator; the build's target checked before any work.
    let out = ray2(&dir, &["render", "s.xml", "--bvh", "s.bvh", "--accel", "embree", "-o", "x.png"]);
    assert_eq!(out.status.code(), Some(2));
    refused(&ray2(&dir, &["build", "s.xml", "-o", "nowhere/s.bvh"]), "the output folder does not exist");
    assert!(!dir.join("x.png").exists());
}

#[test]
fn a_bvh_file_that_shrinks_while_mapped_ends_the_run_in_one_line() {
    // Truncated by another process once ray2 has mapped it (seen in /proc/PID/maps):
    // the next read of its pages faults; one line naming it, exit 1. A render that ends
    // first is a correct one of the whole file.
    let dir = scratch("bvh-file-shrinks");
    scene(&dir, "s.xml", 1024, "4 6 6");
    let mut faulted = 0;
    for _ in 0..3 {
        ok(ray2(&dir, &["build", "s.xml", "-o", "s.bvh", "-q"]));
        let args = ["render", "s.xml", "-q", "--bvh", "s.bvh", "--samples", "4", "-o", "x.png"];
        faulted += usize::from(truncated_while_mapped(&dir, &args, "s.bvh"));
    }
    assert!(faulted > 0, "the truncation never met the render");
}
