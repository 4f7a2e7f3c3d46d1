//! The command line: defaults, overrides, version and stats.

use crate::scene_loading::scene_with;
use crate::support::{ray2_bin, scratch};
use ray2::image::read_png_rgb8;

#[test]
fn renders_to_the_scene_stem_by_default_with_a_stats_line() {
    let dir = scratch("cli-default");
    std::fs::write(
        dir.join("ball.xml"),
        scene_with("<surface type=\"Sphere\"/><light><position>0 0 5</position></light>"),
    )
    .unwrap();
    let out = ray2_bin().args(["render", "ball.xml"]).current_dir(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let (w, h, rgb) = read_png_rgb8(&dir.join("ball.png")).unwrap();
    assert_eq!((w, h), (4, 4));
    assert!(rgb.iter().any(|&b| b > 0), "the sphere is lit");
    for word in ["load", "build", "render", " rays", "Mrays/s"] {
        assert!(stderr.contains(word), "stats line lacks {word}: {stderr}");
    }
}

#[test]
fn samples_threads_and_accel_overrides() {
    let dir = scratch("cli-overrides");
    std::fs::write(
        dir.join("s.xml"),
        scene_with("<surface type=\"Sphere\"/><light><position>0 0 5</position></light>"),
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "s.xml", "-o", "o.png"];
        args.extend(extra);
        let out = ray2_bin().args(&args).current_dir(&dir).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        (read_png_rgb8(&dir.join("o.png")).unwrap().2, stderr)
    };
    let (one, stats1) = run(&[]);
    let (naive, _) = run(&["--accel", "naive", "--threads", "1"]);
    assert_eq!(one, naive, "the default accelerator and the naive scan see the same sphere");
    let (_, stats16) = run(&["--samples", "16"]);
    let rays = |s: &str| -> f64 {
        let part = s.split('|').nth(2).unwrap();
        part.split_whitespace().next().unwrap().parse().unwrap()
    };
    assert!(rays(&stats16) > rays(&stats1) * 8.0, "{stats1} vs {stats16}");
    let out = ray2_bin().args(["render", "s.xml", "--accel", "fast"]).current_dir(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown accelerator \"fast\""));
}

#[test]
fn version_names_the_embree_it_runs() {
    let out = ray2_bin().arg("--version").output().unwrap();
    let v = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(v.starts_with(&format!("ray2 {} (", env!("CARGO_PKG_VERSION"))), "{v}");
    // The version of the library the binary links, as the library itself reports it.
    #[cfg(feature = "embree")]
    assert!(v.contains(&format!("(Embree {})", ray2::embree::VERSION)), "{v}");
    #[cfg(not(feature = "embree"))]
    assert!(v.contains("(built without Embree)"), "{v}");
}

#[test]
fn bench_reports_both_accelerators_side_by_side() {
    let dir = scratch("cli-bench");
    std::fs::write(
        dir.join("s.xml"),
        scene_with("<surface type=\"Sphere\"/><surface type=\"Box\"><minPt>-3 -2 -3</minPt><maxPt>3 -1 3</maxPt></surface><light><position>0 4 5</position></light>"),
    )
    .unwrap();
    let out = ray2_bin().args(["bench", "s.xml", "--repeats", "1"]).current_dir(&dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    for kind in crate::support::built_in() {
        for row in [format!("| {kind:?} |"), format!("| {kind:?} (fast build) |")] {
            assert!(stdout.contains(&row), "{row} missing: {stdout}");
        }
    }
    // The ratio rows compare the two, when both are built in: full builds, then fast.
    assert_eq!(stdout.contains("| Bvh / Embree |"), cfg!(feature = "embree"), "{stdout}");
    assert_eq!(stdout.contains("| Bvh / Embree (fast builds) |"), cfg!(feature = "embree"), "{stdout}");
    assert!(!stdout.contains("hit counts differ"), "{stdout}");
    // No light, no shadow rays: their rate is "–", never NaN.
    std::fs::write(dir.join("dark.xml"), scene_with("<surface type=\"Sphere\"/>")).unwrap();
    let out = ray2_bin().args(["bench", "dark.xml", "--repeats", "1"]).current_dir(&dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains(" | – | ") && !stdout.contains("NaN"), "{stdout}");
}

#[test]
fn no_env_sampling_changes_glossy_reflections_only_and_not_for_parts() {
    let dir = scratch("cli-no-env-sampling");
    let sky = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/data/sky.pfm");
    let rough = "<shader name=\"m\" type=\"Metal\"><eta>0.2 0.4 1.3</eta><k>3.4 2.3 1.7</k>\
                 <roughness>0.3</roughness></shader>";
    let scene = format!(
        "<scene><camera type=\"PerspectiveCamera\"><viewPoint>0 0 5</viewPoint></camera><image>16 16</image>\
         <samples>2</samples><cubemap><filename>{}</filename></cubemap>{rough}\
         <surface type=\"Sphere\"><shader ref=\"m\"/></surface></scene>",
        sky.display()
    );
    std::fs::write(dir.join("g.xml"), scene).unwrap();
    let run = |extra: &[&str]| {
        ray2_bin().args(["render", "g.xml", "--quiet"]).args(extra).current_dir(&dir).output().unwrap()
    };
    for (out, extra) in [("mis.png", None), ("brdf.png", Some("--no-env-sampling"))] {
        let status = run(&["-o", out].into_iter().chain(extra).collect::<Vec<_>>()).status;
        assert!(status.success());
    }
    let (mis, brdf) =
        (read_png_rgb8(&dir.join("mis.png")).unwrap(), read_png_rgb8(&dir.join("brdf.png")).unwrap());
    assert_ne!(mis.2, brdf.2, "the rough sphere is sampled differently");
    // Parts must all be rendered alike: the switch is refused for tiles (a usage error).
    let out = run(&["--no-env-sampling", "--tile", "0/2", "-o", "p.exr"]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!dir.join("p.exr").exists());
}

#[test]
fn build_quality_is_chosen_or_overridden_and_not_for_parts() {
    let dir = scratch("cli-build-quality");
    // 10k triangles, 64 × 64 camera rays: fewer than 2 per triangle, so the fast build.
    std::fs::write(dir.join("b.xml"), crate::support::bunny10k_scene(64, 64)).unwrap();
    let run =
        |extra: &[&str]| ray2_bin().args(["render", "b.xml"]).args(extra).current_dir(&dir).output().unwrap();
    // Embree's or the BVH's (without the embree feature).
    let fast = if cfg!(feature = "embree") { ", Embree fast build," } else { ", fast build |" };
    for (extra, expect_fast) in [
        (&["-o", "auto.png"][..], true),
        (&["-o", "full.png", "--build-quality", "full"][..], false),
        (&["-o", "fast.png", "--build-quality", "fast"][..], true),
        (&["-o", "many.png", "--samples", "9"][..], false), // 9 × 4096 rays: the full build
    ] {
        let out = run(extra);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert_eq!(stderr.contains(fast), expect_fast, "{extra:?}: {stderr}");
    }
    let png = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert!(png("auto.png") == png("full.png"), "the same image from either build");
    for extra in [
        &["--build-quality", "quick", "-o", "x.png"][..],
        &["--build-quality", "fast", "--tile", "0/2", "-o", "p.exr"],
    ] {
        let out = run(extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(!dir.join("x.png").exists() && !dir.join("p.exr").exists());
}

#[test]
fn a_memory_budget_picks_a_compact_structure_or_refuses_one_that_cannot_fit() {
    // The dragon: 871k triangles (16 MB of arrays); Embree's fast layout is estimated at
    // ~96 MB, its compact one ~56 MB, each with up to 32 MB of its allocator's blocks; the
    // BVH's fast layout ~87 MB, its lean one ~19 MB. The process holds ~25 MB before building.
    let dir = scratch("cli-memory");
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dragon.xml");
    let run = |extra: &[&str]| {
        let out = ray2_bin().arg("render").arg(&scene).args(extra).current_dir(&dir).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, roomy) = run(&["-o", "roomy.png", "--memory", "64G"]);
    assert_eq!(code, Some(0), "{roomy}");
    assert!(!roomy.contains("compact"), "{roomy}");
    assert_eq!(roomy.contains(", Embree "), cfg!(feature = "embree"), "Embree's memory is reported: {roomy}");
    let png = |f: &str| std::fs::read(dir.join(f)).unwrap();
    if cfg!(feature = "embree") {
        let (code, tight) = run(&["-o", "tight.png", "--memory", "160M"]);
        assert_eq!(code, Some(0), "{tight}");
        assert!(tight.contains(", Embree fast build, compact, Embree "), "{tight}");
        assert!(png("roomy.png") == png("tight.png"), "the same image from either layout");
    }
    let (code, bvh) = run(&["-o", "bvh.png", "--memory", "140M", "--accel", "bvh"]);
    assert_eq!(code, Some(0), "{bvh}");
    assert!(bvh.contains(", fast build, compact |"), "{bvh}");
    let (code, _) = run(&["-o", "bvh-roomy.png", "--memory", "64G", "--accel", "bvh"]);
    assert_eq!(code, Some(0));
    assert!(png("bvh-roomy.png") == png("bvh.png"), "the same image from either BVH layout");
    for (accel, memory) in [("bvh", "30M"), ("embree", "60M")] {
        let (code, refused) = run(&["-o", "x.png", "--memory", memory, "--accel", accel]);
        assert_eq!(code, Some(2), "{refused}");
        // Without the embree feature, --accel embree is refused for that or for the memory.
        let said = refused.contains(" available") || refused.contains("without the `embree`");
        assert!(said && refused.lines().count() == 1, "{refused}");
    }
    for bad in ["lots", "0", "-1G", "12Q", "1e30T"] {
        let (code, stderr) = run(&["-o", "x.png", "--memory", bad]);
        assert_eq!(code, Some(2), "{bad}: {stderr}");
    }
    assert!(!dir.join("x.png").exists());
}

#[test]
fn a_2018_scene_named_from_its_own_folder_finds_the_framework_files() {
    // `../meshes/teapot.obj` resolves against the framework's scene root `data/scenes/`,
    // found above the scene's folder, also when the scene is named without a folder.
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/conformance2018/data/scenes/lightSampling");
    let out = ray2_bin()
        .args(["render", "--dry-run", "teapot-envlight-light.xml", "-o", "unused.png"])
        .current_dir(&folder)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn crossval_and_bench_fit_their_structures_together_or_refuse_before_building() {
    // The dragon (871k triangles): at 130 MB in all, the two structures are built one
    // after the other in compact forms (the BVH first: it keeps less of its peak; its
    // leanest form since its full compact build would leave too little: the budget sits
    // ~20 MB of resident memory from either edge of that choice and from refusal) and still
    // agree; at 40 MB even their leanest forms cannot be held together (nor, without the
    // embree feature, the BVH's alone), refused at once: by the loader or before building.
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dragon.xml");
    let run = |args: &[&str]| {
        let out = ray2_bin().args(args).arg(&scene).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, stdout, stderr) = run(&["crossval", "--rays", "2000", "--memory", "130M"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    if cfg!(feature = "embree") {
        assert!(
            stdout.contains(
                "through Embree (compact), Bvh (fast build, compact) (built in the order Bvh, Embree)"
            ),
            "{stdout}"
        );
        assert!(stdout.contains("Bvh (fast build, compact) vs Embree (compact): 0 mismatches"), "{stdout}");
    }
    let (code, stdout, _) = run(&["crossval", "--rays", "2000", "--memory", "64G"]);
    assert_eq!(code, Some(0));
    assert!(!stdout.contains("compact"), "{stdout}");
    for command in ["crossval", "bench"] {
        let (code, stdout, stderr) = run(&[command, "--memory", "40M"]);
        assert_eq!(code, Some(2), "{command}: {stdout}{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains("dragon.xml")
                && stderr.contains("acceleration structure")
                && stderr.contains(" available"),
            "{stderr}"
        );
        assert!(stdout.is_empty(), "nothing built or measured: {stdout}");
    }
}
