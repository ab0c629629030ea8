#!/usr/bin/env bash
# Creates the Python environment the MO-Gymnasium bridge runs its workers in.
#   scripts/setup-python.sh [VENV_DIR]      (default: .venv at the repository root)
# Pinned versions; no torch. Idempotent: a venv whose stamp matches is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${1:-.venv}"
python="${PYTHON:-python3}"
requirements="scripts/python-requirements.txt"

if ! command -v "$python" >/dev/null 2>&1; then
    echo "error: $python not found; install Python 3.10–3.12 (Debian: apt-get install python3 python3-venv)" >&2
    exit 1
fi

stamp="$venv/.d3po-requirements"
if [[ -x "$venv/bin/python" && -f "$stamp" ]] && cmp -s "$stamp" "$requirements"; then
    echo "python env $venv is up to date"
    exit 0
fi

"$python" -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet -r "$requirements"
# Check the imports the bridge needs, so a broken install fails here, not mid-training.
"$venv/bin/python" - <<'PY'
import gymnasium, mo_gymnasium, numpy, mujoco, Box2D  # noqa: F401
print(f"gymnasium {gymnasium.__version__}, mo-gymnasium {mo_gymnasium.__version__}, "
      f"numpy {numpy.__version__}, mujoco {mujoco.__version__}")
PY
cp "$requirements" "$stamp"
echo "python env ready: $venv/bin/python (bridge default; override with D3PO_PYTHON)"
