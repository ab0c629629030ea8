//! Puts memory.x where the linker finds it (cortex-m-rt's link.x includes it)
//! and rebuilds when it or a model changes.
fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    println!("cargo:rustc-link-search={dir}");
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=models");
}
