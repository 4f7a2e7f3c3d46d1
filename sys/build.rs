//! Finds Embree 3, generates the raw bindings with bindgen and compiles the C shim.
//!
//! Search order: `EMBREE_DIR` (expects `include/embree3/rtcore.h` and `lib/`), then
//! pkg-config (`embree3`), then Debian's system paths (`/usr/include/embree3`, `-lembree3`;
//! Debian's `libembree-dev` ships no `.pc` file). The version found is passed to dependent
//! crates as links metadata (`DEP_EMBREE3_VERSION`).

use std::env;
use std::path::{Path, PathBuf};

const HINT: &str = "embree3-sys: Embree 3 was not found. Install it with \
`apt-get install libembree-dev libclang-dev` (Debian/Ubuntu), or set EMBREE_DIR to a \
folder holding include/embree3/rtcore.h and lib/libembree3.so";

/// Where the headers are and which library folders to link from.
struct Embree {
    include: PathBuf,
    lib_dirs: Vec<PathBuf>,
}

fn from_embree_dir() -> Option<Embree> {
    let dir = PathBuf::from(env::var_os("EMBREE_DIR")?);
    let include = dir.join("include");
    if !include.join("embree3/rtcore.h").is_file() {
        panic!("embree3-sys: EMBREE_DIR={} has no include/embree3/rtcore.h. {HINT}", dir.display());
    }
    Some(Embree { include, lib_dirs: vec![dir.join("lib"), dir.join("lib64")] })
}

fn from_pkg_config() -> Option<Embree> {
    let lib = pkg_config::Config::new().atleast_version("3.0").cargo_metadata(false).probe("embree3").ok()?;
    let include = lib.include_paths.into_iter().find(|p| p.join("embree3/rtcore.h").is_file())?;
    Some(Embree { include, lib_dirs: lib.link_paths })
}

fn from_system() -> Option<Embree> {
    ["/usr/include", "/usr/local/include"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.join("embree3/rtcore.h").is_file())
        .map(|include| Embree { include, lib_dirs: Vec::new() })
}

/// Reads `RTC_VERSION_STRING` from `rtcore_config.h`.
fn version(include: &Path) -> String {
    let config = std::fs::read_to_string(include.join("embree3/rtcore_config.h"))
        .unwrap_or_else(|e| panic!("embree3-sys: cannot read rtcore_config.h: {e}. {HINT}"));
    config
        .lines()
        .find_map(|l| l.strip_prefix("#define RTC_VERSION_STRING"))
        .map(|v| v.trim().trim_matches('"').to_string())
        .unwrap_or_else(|| "unknown".to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=EMBREE_DIR");
    println!("cargo:rerun-if-changed=shim.c");
    println!("cargo:rerun-if-changed=wrapper.h");

    let embree =
        from_embree_dir().or_else(from_pkg_config).or_else(from_system).unwrap_or_else(|| panic!("{HINT}"));
    let version = version(&embree.include);
    if !version.starts_with("3.") {
        panic!("embree3-sys: found Embree {version}, need 3.x. {HINT}");
    }

    for dir in &embree.lib_dirs {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=embree3");
    println!("cargo:version={version}");
    println!("cargo:rustc-env=EMBREE3_SYS_VERSION={version}");
    println!("cargo:include={}", embree.include.display());

    cc::Build::new().file("shim.c").include(&embree.include).warnings(true).compile("embree3_shim");

    let bindings = bindgen::Builder::default()
        .header("wrapper.h")
        .clang_arg(format!("-I{}", embree.include.display()))
        .allowlist_function("rtc.*|ray2_shim_.*")
        .allowlist_type("RTC.*")
        .allowlist_var("RTC_.*")
        // Rust enums only for types that Rust passes *into* Embree: a value that comes back
        // from C (an error code, flags in a struct Embree fills) and is not a listed
        // variant would be undefined behaviour in a Rust enum. Those are newtypes over
        // the integer (errors, constants) and bitfields (flags).
        .default_enum_style(bindgen::EnumVariation::Rust { non_exhaustive: false })
        .newtype_enum("RTCError|RTCBuildConstants")
        .bitfield_enum("RTC.*Flags")
        .prepend_enum_name(false)
        .derive_default(true)
        .layout_tests(true)
        .generate()
        .unwrap_or_else(|e| panic!("embree3-sys: bindgen failed ({e}); is libclang-dev installed? {HINT}"));
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings.write_to_file(out.join("bindings.rs")).expect("embree3-sys: cannot write bindings.rs");
}
