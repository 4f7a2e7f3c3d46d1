//! The BVH file reader (`render --bvh`) on arbitrary bytes: an error or a hierarchy that
//! traces rays, never a panic or a hang. The header's magic, version, fingerprint, size and
//! checksum are patched in (the fuzzer could never match a checksum), so that the tables
//! and the trees' structure check meet arbitrary bytes. The scene: a mesh used twice
//! (instances), a box and a sphere. Seeds: `ray2 build` of that scene, both layouts.
#![no_main]
use ray2::accel::{bvh_file, Accel, Bvh};
use ray2::math::Vec3;
use ray2::ray::Ray;
use ray2::scene::Scene;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The scene, its fingerprint and a scratch file's path.
fn fixture() -> &'static (Scene, String, PathBuf) {
    static FIXTURE: OnceLock<(Scene, String, PathBuf)> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("ray2-fuzz-bvh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 3 4\n").unwrap();
        let mesh = "<surface type=\"Mesh\"><data>m.obj</data></surface>";
        let xml = format!(
            "<scene><camera type=\"PerspectiveCamera\"/><image>4 4</image>\
             <surface type=\"Group\"><translate>-1 0 0</translate>{mesh}</surface>\
             <surface type=\"Group\"><translate>1 0 0</translate>{mesh}</surface>\
             <surface type=\"Box\"><minPt>-2 -2 -3</minPt><maxPt>2 -1 -2</maxPt></surface>\
             <surface type=\"Sphere\"/></scene>"
        );
        std::fs::write(dir.join("s.xml"), xml).unwrap();
        let scene = Scene::load(&dir.join("s.xml")).unwrap();
        let fingerprint = scene.fingerprint().unwrap();
        (scene, fingerprint, dir.join("fuzzed.bvh"))
    })
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let (scene, fingerprint, path) = fixture();
    let mut bytes = data.to_vec();
    if bytes.len() >= 128 {
        bytes[0..8].copy_from_slice(b"ray2bvh\n");
        bytes[8..12].copy_from_slice(&bvh_file::VERSION.to_le_bytes());
        bytes[16..80].copy_from_slice(fingerprint.as_bytes());
        let size = bytes.len() as u64;
        bytes[104..112].copy_from_slice(&size.to_le_bytes());
        let checksum = bvh_file::checksum(&bytes[128..]);
        bytes[96..104].copy_from_slice(&checksum.to_le_bytes());
    }
    std::fs::write(path, &bytes).unwrap();
    if let Ok((bvh, _)) = Bvh::read_file(path, &scene.geometry, fingerprint) {
        for k in 0..64 {
            let a = k as f32 * 0.1;
            let ray = Ray::new(Vec3::new(a.sin() * 4.0, a.cos(), 5.0), Vec3::new(-a.sin(), -0.2, -1.0));
            let _ = (bvh.intersect(&ray), bvh.occluded(&ray));
        }
    }
});
