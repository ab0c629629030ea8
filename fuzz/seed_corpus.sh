#!/usr/bin/env bash
# Seeds fuzz/corpus/parse_model with small valid model files of several shapes
# (continuous/discrete, 1–3 hidden layers), so the fuzzer starts from files
# that pass every check and mutates from there.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/fuzz/corpus/parse_model"
mkdir -p "$out"
cd "$root"
gen() { cargo run --quiet --example fixture_model -- "$out/$1.d3po" "${@:2}"; }
gen c-3-2-8-2 3 2 8 2
gen c-4-3-8x8-2 4 3 8,8 2
gen d-5-2-6x4x6-3 5 2 6,4,6 3 discrete
gen c-1-1-4-1 1 1 4 1 continuous 7
gen d-2-4-16-5 2 4 16 5 discrete 9
