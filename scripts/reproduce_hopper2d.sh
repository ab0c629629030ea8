#!/usr/bin/env bash
# Paper reproduction on Hopper-2d (docs/RESULTS.md): D3PO, paper preset (or $PRESET),
# 5·10⁶ steps, seeds 0 1 2 in parallel, then each final model evaluated with the
# paper's protocol (App. I) and the authors' code's protocol.
#   scripts/reproduce_hopper2d.sh [OUT_DIR] [STEPS]
# Needs scripts/setup-python.sh first. Wall time here: see docs/RESULTS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/hopper2d}"
steps="${2:-5000000}"
# Extra hyper-parameters for every seed, e.g. EXTRA="--set rollout_steps=512";
# PRESET=authors trains with the authors' public code's values instead.
# Three runs share the cores, so the workers block instead of spinning
# (spinning helps one run alone; oversubscribed it cost 0–20 %, BENCHMARKS §6).
read -r -a extra <<< "${EXTRA:-}"
preset="${PRESET:-paper}"
bin="${D3PO_TRAIN:-target/release/d3po-train}"
[[ -x "$bin" ]] || cargo build --release -p d3po-train
mkdir -p "$out"
for seed in 0 1 2; do
    ( "$bin" train --env gym:mo-hopper-2obj-v5 --preset "$preset" --steps "$steps" --seed "$seed" \
        --set eval_every=500000 --option bridge_worker_spin_us=0 "${extra[@]}" --out "$out/seed$seed" --overwrite --quiet > "$out/seed$seed.log" 2>&1
      for protocol in paper authors; do
          "$bin" eval --model "$out/seed$seed/model.d3po" --env gym:mo-hopper-2obj-v5 \
              --protocol "$protocol" --seed "$seed" --out "$out/seed$seed/eval_$protocol.json" \
              --plot "$out/seed$seed/front_$protocol.svg" \
              >> "$out/seed$seed.log" 2>&1
      done ) &
done
wait
echo "done: $out"
