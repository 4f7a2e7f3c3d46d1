//! The EXR, Radiance HDR and PNG readers on arbitrary bytes (each refuses the others'
//! formats at once, so one target serves all three).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = ray2::image::parse_exr(data);
    let _ = ray2::image::parse_hdr(data);
    let _ = ray2::image::parse_png_rgb8(data);
});
