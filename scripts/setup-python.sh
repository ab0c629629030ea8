#!/usr/bin/env bash
# Creates the Python environment the MO-Gymnasium bridge runs its workers in.
#   scripts/setup-python.sh [VENV_DIR [EXTRA_REQUIREMENTS]]
# VENV_DIR defaults to .venv at the repository root. EXTRA_REQUIREMENTS adds
# a second file on top of the bridge's (the Python package's tests use
# d3po-train/python/requirements-test.txt in .venv-package).
# Pinned versions; no torch. Idempotent: a venv whose stamp matches is reused.
# Safe to run concurrently (test binaries do): one caller builds, the others
# wait on a lock and then find the venv current.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${1:-.venv}"
extra="${2:-}"
python="${PYTHON:-python3}"
requirements="scripts/python-requirements.txt"
stamp="$venv/.d3po-requirements"
if [[ -n "$extra" && ! -f "$extra" ]]; then
    echo "error: no requirements file $extra" >&2
    exit 1
fi
# What the stamp records: every requirement line the venv was made from.
wanted() { cat "$requirements" ${extra:+"$extra"}; }

current() { [[ -x "$venv/bin/python" && -f "$stamp" ]] && cmp -s "$stamp" <(wanted); }

if current; then
    echo "python env $venv is up to date"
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
exec 9<scripts/setup-python.sh
flock 9
# Another caller may have finished while this one waited.
if current; then
    echo "python env $venv is up to date"
    exit 0
fi

# No stamp (it is written last): new, or left by an interrupted run, which
# `venv` and `pip install` complete in place.
echo "creating $venv (pip install of $requirements${extra:+ and $extra} from PyPI; a few minutes the first time)" >&2
if ! "$python" -m venv "$venv"; then
    echo "error: '$python -m venv $venv' failed (Debian: apt-get install python3-venv)" >&2
    exit 1
fi
if ! "$venv/bin/python" -m pip install --quiet --upgrade pip \
    || ! "$venv/bin/python" -m pip install --quiet -r "$requirements" ${extra:+-r "$extra"}; then
    echo "error: pip could not install $requirements${extra:+ and $extra} into $venv: is PyPI reachable from this machine?" \
         "(the output above says why; the MO-Gymnasium bridge and its tests need these packages)" >&2
    exit 1
fi
# Check the imports the bridge needs, so a broken install fails here, not mid-training.
"$venv/bin/python" - <<'PY'
import gymnasium, mo_gymnasium, numpy, mujoco, Box2D  # noqa: F401
print(f"gymnasium {gymnasium.__version__}, mo-gymnasium {mo_gymnasium.__version__}, "
      f"numpy {numpy.__version__}, mujoco {mujoco.__version__}")
PY
wanted > "$stamp"
echo "python env ready: $venv/bin/python (bridge default; override with D3PO_PYTHON)"
