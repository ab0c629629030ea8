#!/usr/bin/env bash
# A short D3PO run on each Python-side paper environment through the bridge:
# proves each runs end to end (train, export, evaluate). Not a result.
#   scripts/smoke_python_envs.sh [OUT_DIR] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/smoke-python}"
steps="${2:-4096}"
bin="${D3PO_TRAIN:-target/release/d3po-train}"
[[ -x "$bin" ]] || cargo build --release -p d3po-train
bash scripts/setup-python.sh
mkdir -p "$out"
for id in gym:mo-hopper-2obj-v5 gym:mo-hopper-v5 gym:mo-ant-2obj-v5 gym:mo-ant-v5 gym:mo-humanoid-v5 \
          mo-lunar-lander-v3 gym:minecart-v0; do
    dir="$out/${id#gym:}"
    start=$(date +%s.%N)
    "$bin" train --env "$id" --steps "$steps" --seed 0 --quiet --set eval_prefs=4 --out "$dir" --overwrite 2> "$dir.log" \
        || { echo "$id: FAILED (see $dir.log)"; tail -5 "$dir.log"; exit 1; }
    end=$(date +%s.%N)
    summary=$(python3 -c "import json,sys; m=json.load(open('$dir/eval.json'))['metrics']; print(f\"HV {m['hv']['value']:.4g}, EU {m['eu']:.4g}, {m['cardinality']} points\")")
    printf '%-22s ok  %6.1f s  %s\n' "$id" "$(echo "$end - $start" | bc)" "$summary"
done
