//! With the `mujoco` feature, writes the directory of libmujoco.so (the one
//! mujoco-rs linked against, `MUJOCO_DYNAMIC_LINK_DIR`, set by
//! `.cargo/config.toml` to what `scripts/setup-mujoco.sh` installs) into the
//! rpath of this package's binaries, tests and benches, so they run without
//! `LD_LIBRARY_PATH`. Without the feature it does nothing.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    // Unset: mujoco-rs found MuJoCo another way (pkg-config, static), which
    // needs no rpath from us.
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
