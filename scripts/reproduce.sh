#!/usr/bin/env bash
# Reproduction runs for docs/RESULTS.md: D3PO with the default (paper) preset on
# one environment, one run per seed, then each *final* model.d3po (no selection
# on evaluation results) evaluated with the paper's protocol (App. I) and the
# authors' code's protocol.
#
#   scripts/reproduce.sh ENV OUT_DIR STEPS [SEED...]        (default seeds 0 1 2 3 4)
#
# Environment variables:
#   EXTRA="--set k=v ..."     hyper-parameter overrides for every run (ablations)
#   OPTIONS="--option k=v"    env options for training and evaluation
#   PRESET=paper|authors      starting preset (default paper)
#   JOBS=2                    runs at once (each is single-threaded)
#   D3PO_TRAIN=path           the binary (default target/release/d3po-train, built if missing)
#
# A seed whose eval_authors.json exists is skipped, so an interrupted
# reproduction is continued by running the same command again (a half-trained
# seed is trained again from the start). Summarise with
#   python3 scripts/summarize_runs.py OUT_DIR
# The plots of all seeds go to OUT_DIR: curves.svg (learning curves, mean ±
# std across seeds), front_paper.svg (every seed's front and the untrained
# policy's) and front_authors.svg.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -lt 3 ]]; then
    sed -n '2,20p' "$0" >&2
    exit 2
fi
env_id=$1 out=$2 steps=$3
shift 3
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(0 1 2 3 4)
bin="${D3PO_TRAIN:-target/release/d3po-train}"
[[ -x "$bin" ]] || cargo build --release -p d3po-train
mkdir -p "$out"
printf '%s\n' "env=$env_id steps=$steps preset=${PRESET:-paper} extra=${EXTRA:-} options=${OPTIONS:-}" > "$out/command.txt"

one_seed() {
    local seed=$1 dir="$out/seed$1"
    [[ -f "$dir/eval_authors.json" ]] && { echo "seed $seed: done already"; return 0; }
    read -r -a extra <<< "${EXTRA:-}"
    read -r -a options <<< "${OPTIONS:-}"
    rm -rf "$dir"
    "$bin" train --env "$env_id" --preset "${PRESET:-paper}" --steps "$steps" --seed "$seed" \
        --set eval_every=$((steps / 10)) "${extra[@]}" "${options[@]}" --out "$dir" --quiet \
        > "$dir.log" 2>&1
    # The untrained policy (model_initial.d3po) under the paper protocol: the
    # baseline every seed must beat.
    "$bin" eval --model "$dir/model_initial.d3po" --env "$env_id" "${options[@]}" \
        --protocol paper --seed "$seed" --out "$dir/eval_untrained_paper.json" >> "$dir.log" 2>&1
    for protocol in paper authors; do
        "$bin" eval --model "$dir/model.d3po" --env "$env_id" "${options[@]}" \
            --protocol "$protocol" --seed "$seed" --out "$dir/eval_$protocol.json" \
            --plot "$dir/front_$protocol.svg" >> "$dir.log" 2>&1
    done
    echo "seed $seed: done"
}
export -f one_seed
export out env_id steps bin
printf '%s\n' "${seeds[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'one_seed {}'
runs=()
for seed in "${seeds[@]}"; do runs+=("$out/seed$seed"); done
"$bin" plot "${runs[@]}" --out "$out" --report eval_paper.json \
    --baseline eval_untrained_paper.json --front-name front_paper.svg
"$bin" plot "${runs[@]}" --out "$out" --report eval_authors.json --baseline none \
    --front-name front_authors.svg
echo "done: $out"
