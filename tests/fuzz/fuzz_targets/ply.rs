//! The PLY reader on arbitrary bytes.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = ray2::scene::parse_ply(data);
});
