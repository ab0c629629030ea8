//! The README against the tree it describes: the Rust version it names is
//! the workspace's `rust-version`, and its layout names every top-level
//! module of d3po-train/src. (Its Rust example runs as a doc test of the
//! `fixtures` library.)

use std::path::Path;

const README: &str = include_str!("../README.md");

#[test]
fn rust_version_is_the_workspace_rust_version() {
    let msrv = env!("CARGO_PKG_RUST_VERSION");
    assert!(!msrv.is_empty(), "the root package inherits rust-version");
    let stated = format!("Rust toolchain ({msrv} or newer");
    assert!(
        README.contains(&stated),
        "README's Set-up must say \"{stated}\" (Cargo.toml: rust-version = \"{msrv}\")"
    );
}

#[test]
fn layout_names_every_top_level_module_of_d3po_train() {
    let layout = README
        .split_once("## Repository layout")
        .map(|(_, rest)| rest)
        .expect("README has a Repository layout section");
    let train = layout
        .split_once("\nd3po-train/")
        .and_then(|(_, rest)| rest.split_once("\nsrc/"))
        .map(|(part, _)| part)
        .expect("the layout has a d3po-train/ entry followed by src/");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("d3po-train/src");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        let listed = if entry.file_type().unwrap().is_dir() {
            format!("{name}/")
        } else if let Some(module) = name.strip_suffix(".rs") {
            if module == "lib" || module == "main" {
                continue;
            }
            format!("{module} ")
        } else {
            continue;
        };
        if !train.contains(&listed) {
            missing.push(listed);
        }
    }
    assert!(
        missing.is_empty(),
        "README's layout of d3po-train/src misses {missing:?}"
    );
}

/// The docs stand alone: every relative link in README.md and docs/*.md
/// names a file of the repository, and nothing cites the design notes that
/// stayed outside it (their facts are in docs/ANCHORS.md).
#[test]
fn docs_link_only_to_files_in_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            files.push(path);
        }
    }
    let mut broken = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let name = file.strip_prefix(root).unwrap().display().to_string();
        if text.contains("reference-systems") {
            broken.push(format!(
                "{name}: cites reference-systems (not in the repository)"
            ));
        }
        for (_, rest) in text.match_indices("](").map(|(i, _)| text.split_at(i + 2)) {
            let Some(target) = rest.split(')').next() else {
                continue;
            };
            let target = target.split('#').next().unwrap_or_default();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            if !file.parent().unwrap().join(target).exists() {
                broken.push(format!("{name}: link to {target}, which does not exist"));
            }
        }
    }
    assert!(broken.is_empty(), "{broken:#?}");
}
