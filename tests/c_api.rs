//! Compiles tests/c/test_api.c against libd3po.a (built by this `cargo test`,
//! as a dev-dependency) and runs it. The expected actions come from
//! d3po-infer's Rust API. Set `D3PO_C_TEST_WRAPPER` (e.g. `valgrind
//! --error-exitcode=1`) to run the C program under a checker, as `.ci/run` does.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

use d3po_infer::Policy;
use fixtures::{Shape, random_model};

/// What `rustc --print native-static-libs` reports for libd3po.a on Linux.
pub const NATIVE_LIBS: &[&str] = &[
    "-lgcc_s",
    "-lutil",
    "-lrt",
    "-lpthread",
    "-lm",
    "-ldl",
    "-lc",
];

/// libd3po.a from this build: cargo writes it beside the test binaries.
fn static_lib() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps.join("libd3po.a"), deps.join("../libd3po.a")]
        .into_iter()
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("libd3po.a not found next to {}", exe.display()))
}

fn scratch_dir() -> PathBuf {
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "d3po-c-api-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compiles `source` against libd3po.a and include/d3po.h.
pub fn compile_c(source: &Path, out: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let status = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
        .arg("-I")
        .arg(root.join("include"))
        .arg(source)
        .arg(static_lib())
        .args(NATIVE_LIBS)
        .arg("-o")
        .arg(out)
        .status()
        .expect("a C compiler (cc) is needed for this test");
    assert!(status.success(), "compiling {} failed", source.display());
}

fn floats_line(v: &[f32]) -> String {
    // `{:e}` prints the shortest form that reads back to the same f32.
    v.iter()
        .map(|x| format!("{x:e}"))
        .collect::<Vec<_>>()
        .join(" ")
        + "\n"
}

#[test]
fn c_program_passes_against_libd3po_a() {
    let dir = scratch_dir();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The building-9d shape: 29 observations, 9 objectives, 23 actions.
    let bytes = random_model(&Shape::continuous(29, 9, &[64, 64], 23), 7);
    let model = dir.join("model.d3po");
    std::fs::write(&model, &bytes).unwrap();

    let mut storage = vec![0f32; 1 << 16];
    let policy = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
    let (obs_dim, pref_dim, act_len) = (policy.obs_dim(), policy.pref_dim(), policy.action_len());
    let uniform = vec![1.0 / pref_dim as f32; pref_dim];
    let local: Vec<f32> = (0..pref_dim).map(|i| (i + 1) as f32).collect();
    let published: Vec<f32> = (0..pref_dim)
        .map(|i| if i == 4 { 1.0 } else { 0.0 })
        .collect();
    let mut text = format!("dims {obs_dim} {pref_dim} {act_len}\n");
    for (k, pref) in [uniform, local, published].iter().enumerate() {
        let obs: Vec<f32> = (0..obs_dim)
            .map(|i| ((i * 7 + k * 13) % 11) as f32 * 0.3 - 1.5)
            .collect();
        let mut action = vec![0f32; act_len];
        policy.act(&obs, pref, &mut action).unwrap();
        text += &floats_line(pref);
        text += &floats_line(&obs);
        text += &floats_line(&action);
    }
    let cases = dir.join("cases.txt");
    std::fs::write(&cases, text).unwrap();

    let exe = dir.join("test_api");
    compile_c(&root.join("tests/c/test_api.c"), &exe);
    let service = format!("d3po-c-test/{}", dir.file_name().unwrap().to_string_lossy());
    let wrapper = std::env::var("D3PO_C_TEST_WRAPPER").unwrap_or_default();
    let mut words = wrapper.split_whitespace();
    let mut cmd = match words.next() {
        Some(tool) => {
            let mut c = Command::new(tool);
            c.args(words).arg(&exe);
            c
        }
        None => Command::new(&exe),
    };
    let output = cmd
        .arg(&model)
        .arg(&cases)
        .arg(&service)
        .arg(env!("CARGO_PKG_VERSION"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "C test failed ({}):\n{stderr}",
        output.status
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("all C API checks passed"));
    std::fs::remove_dir_all(&dir).ok();
}
