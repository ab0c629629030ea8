#!/usr/bin/env bash
# End-to-end browser test of `d3po-train demo` (issue 7), and of every kind
# of plot `d3po-train` draws (issue 18), in headless Chromium.
#
#   bash tests/browser/run.sh            # from the repository root
#
# 1. installs Chromium (Debian `chromium`, `chromium-driver`) with apt-get if
#    missing, and playwright-core from tests/browser/package-lock.json;
# 2. uses the d3po-train binary `cargo test --workspace` builds (a no-op in
#    CI, which ran the tests just before), or $D3PO_BIN;
# 3. trains a tiny building-9d model (4096 steps, quiet), unless MODEL=FILE
#    names one (e.g. runs/building-9d-s0/model.d3po from the README's main job);
# 4. starts the demo on a free port (--port 0; the URL, with the run's token,
#    read from its stdout), runs demo.test.mjs, and always stops the demo (trap);
# 5. writes the screenshot to docs/demo-screenshot.png (SCREENSHOT=… to change);
# 6. draws each kind of plot from tiny runs (2-d front with the known front
#    and two seeds' curves on DST, 3-d on minecart, 9-d parallel and pairwise
#    on building-9d, `metrics --plot`, `eval --plot`) plus the committed
#    docs/results plots, and runs plots.test.mjs on them: valid SVG, labels
#    inside the picture, no two labels overlapping.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
SCREENSHOT=${SCREENSHOT:-$ROOT/docs/demo-screenshot.png}

if ! command -v chromium >/dev/null 2>&1; then
    echo "== installing chromium (apt-get)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        chromium chromium-driver >/dev/null
fi
if [ ! -d tests/browser/node_modules/playwright-core ]; then
    echo "== npm ci (playwright-core)"
    (cd tests/browser && npm ci --no-audit --no-fund --silent)
fi

# The binary: $D3PO_BIN if given, else the one `cargo test --workspace`
# builds for the integration tests (target/debug/d3po-train, optimised test
# profile). Running exactly CI's test build makes this a no-op in .ci/run;
# `cargo build --profile test` would not be (different feature unification
# with dev-dependencies, so a full rebuild).
if [ -n "${D3PO_BIN:-}" ]; then
    BIN=$D3PO_BIN
else
    echo "== building d3po-train (cargo test --workspace --no-run)"
    cargo test -q -j2 --workspace --no-run
    BIN=$CARGO_TARGET_DIR/debug/d3po-train
fi

WORK=$(mktemp -d)
DEMO_PID=
cleanup() {
    if [ -n "$DEMO_PID" ]; then
        # Stop the server first (so it restarts nothing), then its policy
        # process; that one would also exit by itself once its parent is gone.
        local kids
        kids=$(pgrep -P "$DEMO_PID" || true)
        kill "$DEMO_PID" 2>/dev/null || true
        wait "$DEMO_PID" 2>/dev/null || true
        if [ -n "$kids" ]; then kill $kids 2>/dev/null || true; fi
    fi
    rm -rf "$WORK"
}
trap cleanup EXIT

if [ -z "${MODEL:-}" ]; then
    echo "== training a tiny building-9d model"
    # (end-of-run evaluation cut to 2 preferences × 1 episode: only the model matters here)
    "$BIN" train --env building-9d --steps 4096 --seed 0 --out "$WORK/run" --quiet \
        --set eval_prefs=2 --set eval_episodes=1
    MODEL=$WORK/run/model.d3po
fi

echo "== starting the demo"
"$BIN" demo --model "$MODEL" --port 0 --speed 50 >"$WORK/demo.out" 2>"$WORK/demo.err" &
DEMO_PID=$!
URL=
for _ in $(seq 1 300); do
    URL=$(sed -n 's/^d3po demo listening on \(http:[^ ]*\)$/\1/p' "$WORK/demo.out")
    [ -n "$URL" ] && break
    if ! kill -0 "$DEMO_PID" 2>/dev/null; then
        echo "the demo exited:"; cat "$WORK/demo.err"; exit 1
    fi
    sleep 0.1
done
[ -n "$URL" ] || { echo "the demo printed no URL"; cat "$WORK/demo.err"; exit 1; }
echo "   $URL"

echo "== browser test"
status=0
DEMO_URL=$URL SCREENSHOT=$SCREENSHOT node tests/browser/demo.test.mjs || status=$?
if [ "$status" -ne 0 ]; then
    echo "---- demo stderr"; tail -n 50 "$WORK/demo.err"
fi
[ "$status" -eq 0 ] || exit "$status"

echo "== plots"
P=$WORK/plots
mkdir -p "$P/docs"
tiny() { # ENV SEED DIR [extra train args]
    local env=$1 seed=$2 dir=$3; shift 3
    "$BIN" train --env "$env" --steps 4096 --seed "$seed" --out "$dir" --quiet \
        --set eval_every=2048 --set eval_prefs=4 --set eval_episodes=1 "$@" 2>/dev/null
}
tiny deep-sea-treasure-v0 0 "$WORK/dst-s0"
tiny deep-sea-treasure-v0 1 "$WORK/dst-s1"
"$BIN" plot "$WORK/dst-s0" "$WORK/dst-s1" --out "$P/dst" 2>/dev/null
"$BIN" eval --model "$WORK/dst-s0/model.d3po" --env deep-sea-treasure-v0 --prefs 4 \
    --episodes 1 --plot "$P/dst/eval.svg" >/dev/null
tiny minecart-v0 0 "$WORK/minecart"
"$BIN" plot "$WORK/minecart" --out "$P/minecart" 2>/dev/null
tiny building-9d 0 "$WORK/building"
"$BIN" plot "$WORK/building" --out "$P/building" 2>/dev/null
"$BIN" plot "$WORK/building" --out "$P/building" --pairwise --front-name front_pairwise.svg 2>/dev/null
"$BIN" metrics --front "$WORK/building/front.csv" --ref 0,0,0,0,0,0,0,0,0 \
    --plot "$P/building/metrics.svg" >/dev/null
cp "$WORK/building/front.svg" "$P/building/train_front.svg"
# The committed plots (docs/results/hopper2d predates this writer and its
# data were not kept: it is redrawn when the Hopper rows are re-run).
for d in docs/results/*/; do
    case "$d" in */hopper2d/) continue ;; esac
    cp -r "$d" "$P/docs/"
done
PLOTS=$P node tests/browser/plots.test.mjs
