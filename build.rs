//! Carries the Embree version that `embree3-sys` found (its links metadata,
//! `DEP_EMBREE3_VERSION`) into `ray2 --version`. Without the `embree` feature the
//! variable is absent and the version reads "not built in".

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_EMBREE3_VERSION");
    let embree = std::env::var("DEP_EMBREE3_VERSION")
        .map(|v| format!("Embree {v}"))
        .unwrap_or_else(|_| "built without Embree".to_string());
    println!("cargo:rustc-env=RAY2_EMBREE_VERSION={embree}");
}
