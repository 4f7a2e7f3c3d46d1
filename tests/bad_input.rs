//! Bad input ends in one clear line naming the file and position, exit code 2, no panic
//! and no output file.

use crate::scene_loading::scene_with;
use crate::support::{ray2_bin, scratch};
use std::path::Path;

/// Writes `scene` to a file, renders it through the CLI, and returns stderr; asserts the
/// exit code and that no image appeared.
pub fn fails_with(test: &str, scene: &str, expected: &str) {
    fails_with_args(test, scene, &[], expected)
}

/// [`fails_with`] with more arguments to `ray2 render`.
pub fn fails_with_args(test: &str, scene: &str, args: &[&str], expected: &str) {
    let dir = scratch(&format!("bad-input-{test}"));
    let path = dir.join("s.xml");
    std::fs::write(&path, scene).unwrap();
    let out = ray2_bin()
        .args(["render", "s.xml", "-o", "out.png", "--quiet"])
        .args(args)
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{test}: {stderr}");
    assert!(stderr.contains(expected), "{test}: expected {expected:?} in {stderr:?}");
    assert_eq!(stderr.lines().count(), 1, "{test}: one line, got {stderr:?}");
    assert!(!stderr.contains("panicked"), "{test}: {stderr}");
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(files, vec![std::ffi::OsString::from("s.xml")], "{test}: left files behind");
}

#[test]
fn malformed_and_truncated_xml() {
    fails_with("truncated", "<scene>\n  <camera type=\"PerspectiveCamera\">", "s.xml:2:");
    fails_with("truncated-msg", "<scene>\n<image>", "<image> is not closed");
    fails_with("mismatched", "<scene>\n  <image>1 1</imag>\n</scene>", "s.xml:2:");
    fails_with("empty", "", "no root element");
    fails_with("not-xml", "hello", "text outside the root element");
}

#[test]
fn unknown_elements_and_types_get_suggestions() {
    fails_with(
        "unknown-type",
        &scene_with("\n<shader type=\"Glas\"/>"),
        "s.xml:5:1: unknown shader type \"Glas\" (did you mean \"Glass\"? expected one of Lambertian, Phong, CookTorrance, Glass, Glazed, Metal, RGBNormals)",
    );
    fails_with(
        "unknown-element",
        &scene_with("<surfce type=\"Sphere\"/>"),
        "s.xml:4:1: unknown element <surfce> in <scene> (did you mean <surface>?)",
    );
    fails_with("no-type", &scene_with("<surface/>"), "s.xml:4:1: <surface> needs a type=");
    fails_with(
        "unknown-field",
        &scene_with("<surface type=\"Sphere\"><radios>2</radios></surface>"),
        "unknown element <radios> in <surface> (did you mean <radius>?)",
    );
}

#[test]
fn undefined_and_mistyped_refs() {
    fails_with(
        "undefined",
        &scene_with("<surface type=\"Sphere\"><shader ref=\"nope\"/></surface>"),
        "s.xml:4:24: undefined reference \"nope\"",
    );
    fails_with(
        "mistyped",
        &scene_with(
            "<shader name=\"s\" type=\"Lambertian\"/><surface type=\"Sphere\"><center ref=\"s\"/></surface>",
        ),
        "\"s\" names a shader, not a value",
    );
}

#[test]
fn bad_numbers_and_sizes() {
    fails_with(
        "nan",
        &scene_with("<surface type=\"Sphere\"><radius>NaN</radius></surface>"),
        "s.xml:4:24: <radius> must be a positive number at most 1e17, found \"NaN\"",
    );
    fails_with(
        "arity",
        &scene_with("<surface type=\"Sphere\"><center>1 2</center></surface>"),
        "s.xml:4:24: <center> must be 3 numbers of magnitude at most 1e17, found \"1 2\"",
    );
    fails_with(
        "zero-image",
        "<scene><camera type=\"PerspectiveCamera\"/><image>0 10</image></scene>",
        "<image> must be two whole numbers",
    );
    fails_with(
        "huge-image",
        "<scene><camera type=\"PerspectiveCamera\"/><image>100000 100000</image></scene>",
        "<image> must be two whole numbers W H, each from 1 to 65536",
    );
    fails_with(
        "zero-samples",
        &scene_with("<samples>0</samples>"),
        "<samples> must be a whole number from 1",
    );
    fails_with(
        "zero-scale",
        &scene_with("<surface type=\"Group\"><scale>0 1 1</scale><surface type=\"Sphere\"/></surface>"),
        "transform is not invertible",
    );
    fails_with("no-camera", "<scene><image>1 1</image></scene>", "the scene has no <camera>");
}

#[test]
fn bad_extension_parameters() {
    fails_with(
        "metal-without-k",
        &scene_with("<shader type=\"Metal\"><eta>1 1 1</eta></shader>"),
        "s.xml:4:1: a Metal needs <eta> and <k>",
    );
    fails_with(
        "metal-negative-eta",
        &scene_with("<shader type=\"Metal\"><eta>1 -1 1</eta><k>1 1 1</k></shader>"),
        "a Metal's <eta> must be positive",
    );
    fails_with(
        "rectangle-up-along-normal",
        &scene_with(
            "<light type=\"RectangleLight\"><normalDir>0 -1 0</normalDir><upDir>0 2 0</upDir></light>",
        ),
        "a RectangleLight's upDir is zero or parallel to its normalDir",
    );
    fails_with(
        "spot-without-direction",
        &scene_with("<light type=\"SpotLight\"><position>0 1 0</position></light>"),
        "a SpotLight needs a non-zero <direction>",
    );
    fails_with(
        "negative-aperture",
        "<scene><camera type=\"PerspectiveCamera\"><aperture>-1</aperture></camera><image>4 4</image></scene>",
        "s.xml:1:41: <aperture> must be a number from 0 to 1e17, found \"-1\"",
    );
    fails_with(
        "aperture-on-parallel",
        "<scene><camera type=\"ParallelCamera\"><aperture>1</aperture></camera><image>4 4</image></scene>",
        "s.xml:1:38: unknown element <aperture> in <camera>",
    );
    fails_with(
        "unknown-filter",
        &scene_with("<cubemap><filename>x.pfm</filename><filter>trilinear</filter></cubemap>"),
        "<filter> must be nearest or bilinear, found \"trilinear\"",
    );
}

#[test]
fn missing_and_broken_mesh_files() {
    fails_with(
        "missing-mesh",
        &scene_with("<surface type=\"Mesh\">\n<data>missing.obj</data></surface>"),
        "s.xml:5:1: missing.obj: cannot open: no such file",
    );
    let dir = scratch("bad-input-broken-obj-data");
    let obj = dir.join("broken.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    fails_with(
        "broken-obj",
        &scene_with(&format!("<surface type=\"Mesh\"><data>{}</data></surface>", obj.display())),
        "broken.obj: cannot read OBJ",
    );
}

#[test]
fn missing_scene_directory_and_bad_output() {
    let dir = scratch("bad-input-cli");
    let run = |args: &[&str]| {
        let out = ray2_bin().args(args).current_dir(&dir).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, err) = run(&["render", "nothere.xml"]);
    assert_eq!(code, Some(2));
    assert_eq!(err.trim(), "ray2: error: nothere.xml: cannot open: no such file");
    let (code, err) = run(&["render", "."]);
    assert_eq!(code, Some(2));
    assert!(err.contains("is a directory"), "{err}");

    std::fs::write(dir.join("ok.xml"), scene_with("<surface type=\"Sphere\"/>")).unwrap();
    let (code, err) = run(&["render", "ok.xml", "-o", "out.jpg", "-q"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("out.jpg: unknown output format \"jpg\""), "{err}");
    let (code, err) = run(&["render", "ok.xml", "-o", "no/such/dir/out.png", "-q"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("the output folder does not exist"), "{err}");
    assert!(!Path::new(&dir.join("out.jpg")).exists());
}

#[test]
fn broken_textures_and_cubemaps() {
    let dir = scratch("bad-input-assets-data");
    std::fs::write(dir.join("short.pfm"), b"PF\n3 4\n-1\n\0\0\0\0").unwrap();
    std::fs::write(dir.join("square.pfm"), [b"PF\n2 2\n-1\n".as_slice(), &[0u8; 48]].concat()).unwrap();
    std::fs::write(dir.join("fake.png"), b"not a png").unwrap();
    std::fs::write(dir.join("fake.exr"), b"v/1\x01\x02\0\0not an exr").unwrap();
    std::fs::write(dir.join("fake.hdr"), b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999999 +X 99999999\n")
        .unwrap();
    let at = |f: &str| dir.join(f).display().to_string();
    fails_with(
        "truncated-pfm",
        &scene_with(&format!("<cubemap>\n<filename>{}</filename></cubemap>", at("short.pfm"))),
        "short.pfm: truncated data: 3×4 needs 144 bytes, the file has 4",
    );
    fails_with(
        "not-a-cross",
        &scene_with(&format!("<cubemap><filename>{}</filename></cubemap>", at("square.pfm"))),
        "a cubemap must be a 3×4 cross",
    );
    fails_with(
        "missing-cubemap",
        &scene_with("<cubemap><filename>nowhere.pfm</filename></cubemap>"),
        "nowhere.pfm: cannot open: no such file",
    );
    fails_with(
        "fake-png",
        &scene_with(&format!(
            "<surface type=\"Sphere\"><shader type=\"Phong\"><texture type=\"RepeatTexture\">\
             <image>{}</image></texture></shader></surface>",
            at("fake.png")
        )),
        "fake.png: Invalid PNG signature.",
    );
    fails_with(
        "fake-exr",
        &scene_with(&format!("<cubemap><filename>{}</filename></cubemap>", at("fake.exr"))),
        "fake.exr: not supported: too new file feature flags",
    );
    fails_with(
        "absurd-hdr",
        &scene_with(&format!("<cubemap><filename>{}</filename></cubemap>", at("fake.hdr"))),
        "fake.hdr: 99999999×99999999 pixels is more than the 268435456 accepted",
    );
    fails_with(
        "glazed-without-substrate",
        &scene_with("<shader type=\"Glazed\"><refractiveIndex>1.5</refractiveIndex></shader>"),
        "a Glazed shader needs a <substrate>",
    );
    fails_with(
        "texture-ref-to-shader",
        &scene_with(
            "<shader name=\"a\" type=\"Phong\"/><shader type=\"Phong\"><texture ref=\"a\"/></shader>",
        ),
        "\"a\" names a shader, not a texture",
    );
}

/// `depth` groups nested inside each other around one sphere.
fn nested_groups(depth: usize) -> String {
    let mut s = String::with_capacity(depth * 40);
    for _ in 0..depth {
        s.push_str("<surface type=\"Group\"><translate>0.0001 0 0</translate>");
    }
    s.push_str("<surface type=\"Sphere\"/>");
    for _ in 0..depth {
        s.push_str("</surface>");
    }
    scene_with(&format!("{s}<light><position>0 0 5</position></light>"))
}

#[test]
fn deeply_nested_groups_load_or_fail_cleanly() {
    // Fifty thousand levels load and render (the loader runs on a thread of its own).
    let dir = scratch("deep-groups");
    std::fs::write(dir.join("deep.xml"), nested_groups(50_000)).unwrap();
    let out = ray2_bin().args(["render", "deep.xml", "-q"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("deep.png").is_file());
    // Beyond the nesting limit: a clean error, not a stack overflow.
    fails_with("too-deep", &nested_groups(150_000), "elements nested deeper than 100000 levels");
}

#[test]
fn stacked_glazed_coats_are_bounded() {
    let mut s = String::from("<shader name=\"s0\" type=\"Phong\"/>");
    for k in 1..=20 {
        s.push_str(&format!(
            "<shader name=\"s{k}\" type=\"Glazed\"><refractiveIndex>1.5</refractiveIndex><substrate ref=\"s{}\"/></shader>",
            k - 1
        ));
    }
    fails_with("coats", &scene_with(&s), "Glazed coats stacked deeper than 16");
}

#[test]
fn entities_do_not_expand() {
    let bomb = "<?xml version=\"1.0\"?><!DOCTYPE s [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;\">]>\
                <scene><camera type=\"PerspectiveCamera\"/><image>1 1</image><exposure>&b;</exposure></scene>";
    fails_with("entity", bomb, "s.xml:1:");
}

#[test]
fn broken_ply_meshes_and_directories() {
    let dir = scratch("bad-input-ply-data");
    let header =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                  element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    std::fs::write(dir.join("index.ply"), format!("{header}0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")).unwrap();
    std::fs::write(dir.join("short.ply"), format!("{header}0 0 0\n1 0 0\n0 1 0\n3 0 1")).unwrap();
    std::fs::write(dir.join("huge.ply"), header.replace("vertex 3", "vertex 999999999999")).unwrap();
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    let mesh = |f: &str| {
        scene_with(&format!("<surface type=\"Mesh\"><data>{}</data></surface>", dir.join(f).display()))
    };
    fails_with(
        "ply-index",
        &mesh("index.ply"),
        "index.ply: face 0: vertex index 7 out of range (3 vertices)",
    );
    fails_with("ply-short", &mesh("short.ply"), "short.ply: face 0: unexpected end of data");
    fails_with("ply-huge", &mesh("huge.ply"), "more than the data can hold");
    fails_with("mesh-dir", &mesh("folder.obj"), "folder.obj: is a directory, expected a file");
    fails_with("mesh-ext", &mesh("x.stl"), "unknown mesh format");
}

#[test]
fn png_headers_claiming_absurd_sizes_are_refused_before_allocating() {
    let dir = scratch("bad-input-png-data");
    // A valid PNG signature and IHDR claiming 100000×100000 RGB, and no image data.
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    let mut crc = flate2::Crc::new();
    crc.update(&ihdr);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc.sum().to_be_bytes());
    // An empty IDAT chunk, so the decoder's header reading completes.
    let mut crc = flate2::Crc::new();
    crc.update(b"IDAT");
    png.extend(0u32.to_be_bytes());
    png.extend(b"IDAT");
    png.extend(crc.sum().to_be_bytes());
    std::fs::write(dir.join("huge.png"), png).unwrap();
    let scene = scene_with(&format!(
        "<texture name=\"t\" type=\"RepeatTexture\"><image>{}</image></texture>",
        dir.join("huge.png").display()
    ));
    fails_with("png-huge", &scene, "100000×100000 pixels is more than the 268435456 accepted");
}

#[test]
fn non_finite_pixels_are_counted_and_written_black() {
    let dir = scratch("non-finite");
    let scene = scene_with("<exposure>3e38</exposure><surface type=\"Sphere\"/><light><position>0 0 5</position><intensity>1e30 1e30 1e30</intensity></light>");
    std::fs::write(dir.join("s.xml"), scene).unwrap();
    let out = ray2_bin().args(["render", "s.xml", "-q"]).current_dir(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(stderr.matches("warning").count(), 1, "{stderr}");
    assert!(stderr.contains("pixels were NaN or infinite and were written as black"), "{stderr}");
}

#[test]
fn a_missing_material_library_is_a_warning() {
    let dir = scratch("missing-mtl");
    std::fs::write(dir.join("m.obj"), "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n")
        .unwrap();
    std::fs::write(dir.join("s.xml"), scene_with("<surface type=\"Mesh\"><data>m.obj</data></surface>"))
        .unwrap();
    let out = ray2_bin().args(["render", "s.xml", "-q"]).current_dir(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("ray2: warning: ") && stderr.contains("m.obj: material library gone.mtl not found"),
        "{stderr}"
    );
}
