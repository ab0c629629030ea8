//! include/d3po.h must be what cbindgen generates from this crate now.
//! `D3PO_BLESS=1 cargo test -p d3po-ffi --test header` (or scripts/gen-header.sh)
//! rewrites it.

use std::path::Path;

#[test]
fn committed_header_is_fresh() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .unwrap()
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../include/d3po.h");
    if std::env::var_os("D3PO_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/d3po.h is stale: regenerate it with `scripts/gen-header.sh` \
         (D3PO_BLESS=1 cargo test -p d3po-ffi --test header) and commit it"
    );
}
