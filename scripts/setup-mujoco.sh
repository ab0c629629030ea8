#!/usr/bin/env bash
# Installs MuJoCo 3.17.0 for the native MuJoCo envs (cargo feature `mujoco` of
# d3po-train) from PyPI, nothing else:
#   scripts/setup-mujoco.sh
# makes the venv .venv-mujoco (pins: scripts/mujoco-requirements.txt) and
# .venv-mujoco/mujoco-lib/, a directory with libmujoco.so → the wheel's
# libmujoco.so.3.17.0. `.cargo/config.toml` points MUJOCO_DYNAMIC_LINK_DIR
# there (mujoco-rs links against it) and d3po-train's build script writes the
# same directory into the binaries' rpath, so nothing needs LD_LIBRARY_PATH.
# The venv's Python is also the reference the fidelity data are made with
# (tests/data/mujoco/generate.py), on the very library the Rust side links.
# Idempotent (a venv whose stamp matches is reused) and safe to run
# concurrently (one caller builds under a lock, the others wait).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv-mujoco
python="${PYTHON:-python3}"
requirements="scripts/mujoco-requirements.txt"
stamp="$venv/.d3po-requirements"
libdir="$venv/mujoco-lib"

current() {
    [[ -x "$venv/bin/python" && -f "$stamp" && -e "$libdir/libmujoco.so" ]] \
        && cmp -s "$stamp" "$requirements"
}

if current; then
    echo "mujoco env $venv is up to date ($libdir)"
    exit 0
fi

if ! command -v "$python" >/dev/null 2>&1; then
    echo "error: $python not found; install Python 3.10–3.12 (Debian: apt-get install python3 python3-venv)" >&2
    exit 1
fi
if ! command -v flock >/dev/null 2>&1; then
    echo "error: flock not found (util-linux); it serialises concurrent set-ups" >&2
    exit 1
fi

# The lock is this script itself: nothing to create, clean up or ignore.
exec 9<scripts/setup-mujoco.sh
flock 9
if current; then
    echo "mujoco env $venv is up to date ($libdir)"
    exit 0
fi

echo "creating $venv (pip install of $requirements from PyPI: the mujoco 3.17.0 wheel and its Python reference)" >&2
if ! "$python" -m venv "$venv"; then
    echo "error: '$python -m venv $venv' failed (Debian: apt-get install python3-venv)" >&2
    exit 1
fi
if ! "$venv/bin/python" -m pip install --quiet --upgrade pip \
    || ! "$venv/bin/python" -m pip install --quiet -r "$requirements"; then
    echo "error: pip could not install $requirements into $venv: is PyPI reachable from this machine?" \
         "(the output above says why; the native MuJoCo envs need the library of the mujoco wheel)" >&2
    exit 1
fi

# The wheel's library, by the version mujoco-rs expects: another version is an
# error here, not a crash or a silent difference at run time.
lib=$("$venv/bin/python" - <<'PY'
import mujoco, pathlib
assert mujoco.__version__ == "3.17.0", f"mujoco {mujoco.__version__}, expected 3.17.0"
lib = pathlib.Path(mujoco.__file__).parent / "libmujoco.so.3.17.0"
assert lib.is_file(), f"{lib} is missing from the mujoco wheel"
print(lib.resolve())
PY
) || { echo "error: the mujoco wheel in $venv has no libmujoco.so.3.17.0 (see above)" >&2; exit 1; }

mkdir -p "$libdir"
# libmujoco.so for the linker (-lmujoco), libmujoco.so.3.17.0 (the SONAME) for the loader.
ln -sfn "$lib" "$libdir/libmujoco.so.3.17.0"
ln -sfn libmujoco.so.3.17.0 "$libdir/libmujoco.so"
cp "$requirements" "$stamp"
echo "mujoco ready: $(cd "$libdir" && pwd)/libmujoco.so -> $lib"
echo "build with: cargo build --release -p d3po-train --features mujoco"
