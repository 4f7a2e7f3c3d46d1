//! The scene loader on arbitrary text: an error or a scene, never a panic or a hang.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = ray2::scene::Scene::parse(text, std::path::Path::new("fuzz.xml"));
    }
});
