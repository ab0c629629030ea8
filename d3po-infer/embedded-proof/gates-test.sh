#!/usr/bin/env bash
# Proves that run.sh's checks fail on what once passed them. Copies of the
# logs of the last run (target/embedded-proof), doctored one way each, go
# through run.sh's own check functions: each must stop with its
# "embedded proof:" line, and the untouched copies must pass. The C
# anchor's lines are made from Rust's act_with: 15 and 26 ulp off, as the
# real anchor's are, pass; twice the value fails. Run after run.sh (.ci/run
# does); about a second.
set -euo pipefail
shopt -s inherit_errexit
# shellcheck source-path=SCRIPTDIR source=run.sh
source "$(dirname "$0")/run.sh"
src=$out
for f in expected "${boards[@]}" footprint; do
  [[ -s $src/$f.txt ]] || {
    echo "gates test: no $src/$f.txt: run run.sh first" >&2
    exit 1
  }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
copy=$tmp/logs

# A line in anchor.c's format from Rust's first three act_with values, each
# with its bits moved by the given integer (ulps; 8388608 doubles it).
anchor_line() { # label bits0 bits1 bits2
  local v line d=("$2" "$3" "$4") k
  read -ra v < <(grep '^= building9d act_with ' "$copy/expected.txt")
  line="C $1 act: 26000 instructions; action[0..3] bits"
  for k in 0 1 2; do
    line+=" $(printf '%08x' $((16#${v[3 + k]} + d[k])))"
  done
  echo "$line"
}

fresh() {
  rm -rf "$copy"
  mkdir -p "$copy"
  for f in expected "${boards[@]}" footprint; do cp "$src/$f.txt" "$copy/"; done
  { anchor_line "plain  " 0 -15 26 && anchor_line blocked 0 -15 26; } >"$copy/anchor.txt"
  fp_text=15568
  fp_builtins=1076
}

all_checks() {
  out=$copy
  check_host
  for b in "${boards[@]}"; do check_board "$b" "doctored copy" >/dev/null; done
  check_footprint >/dev/null
  check_anchor >/dev/null
  gate_budgets >/dev/null
}

cases=0
expect() { # pass|fail description (the logs are doctored before)
  local rc last
  cases=$((cases + 1))
  # errexit stays on inside the subshell: it is not part of an || list.
  set +e
  (
    set -e
    all_checks
  ) >"$tmp/stdout" 2>"$tmp/stderr"
  rc=$?
  set -e
  last=$(tail -n 1 "$tmp/stderr")
  if [[ $1 == pass ]]; then
    if ((rc != 0)); then
      cat "$tmp/stderr" >&2
      echo "gates test: FAILED: $2 did not pass" >&2
      exit 1
    fi
    echo "gates test: $2: passes"
  elif ((rc == 0)); then
    echo "gates test: FAILED: $2 passed the checks" >&2
    exit 1
  elif [[ $last != "embedded proof: "* ]]; then
    cat "$tmp/stderr" >&2
    echo "gates test: FAILED: $2 failed without its one line" >&2
    exit 1
  else
    echo "gates test: $2: fails with \"$last\""
  fi
}

# The last hex digit of the first value of a result line, changed.
flip() { # file line-prefix
  awk -v p="$2" '!done && index($0, p) == 1 {
      d = substr($4, 8, 1); $4 = substr($4, 1, 7) (d == "0" ? "1" : "0"); done = 1 } 1' \
    "$1" >"$tmp/flip" && mv "$tmp/flip" "$1"
}

fresh
expect pass "the last run's logs (anchor 15 and 26 ulp off)"

# The issue's case: a flipped weight with a stale checksum, in the file both
# sides embed: each side prints one error line for building9d instead of its
# ten, and its boards no building9d budget line.
fresh
for f in expected "${boards[@]}"; do
  sed -i -e '/^= building9d from_bytes truncated /s/.*/= building9d from_bytes unexpected error: checksum mismatch/' \
    -e '/^= building9d /{/unexpected/!d}' -e '/^budget building9d /d' "$copy/$f.txt"
done
expect fail "stale checksum on host and boards"

fresh
last=$(grep -n '^=' "$copy/m3.txt" | tail -n 1 | cut -d: -f1)
sed -i "${last}d" "$copy/m3.txt"
expect fail "M3 lost its last result line"

fresh
flip "$copy/m4f-s.txt" "= building9d act_with "
expect fail "M4F opt s: one act_with value differs in its last bits"

fresh
echo "= discrete act_discrete unexpected error: wrong action kind" >>"$copy/m7.txt"
expect fail "M7 printed an unexpected error line"

fresh
sed -i '/^budget /d' "$copy/"{m4f,m4f-s,m7,m3}.txt
expect fail "no board printed a budget line"

fresh
sed -i '/^budget building9d act /d' "$copy/m7.txt"
expect fail "M7 printed no budget line for building9d act"

fresh
sed -i '/^budget tiny sample /d' "$copy/m3.txt"
expect fail "M3 printed no budget line for tiny sample (not gated)"

fresh
sed -i 's/^\(budget building9d act_with instructions\) [0-9]*/\1 0/' "$copy/m4f.txt"
expect fail "M4F act_with measured 0 instructions"

fresh
sed -i 's/^\(budget building9d act_with instructions [0-9]* stack\) [0-9]*/\1 2000/' "$copy/m3.txt"
expect fail "M3 act_with stack 2000 B"

fresh
: >"$copy/footprint.txt"
expect fail "the footprint build printed nothing"

fresh
fp_text=16524
fp_builtins=0
expect fail "footprint .text 16,524 B with no compiler_builtins counted"

fresh
anchor_line plain 0 0 0 >"$copy/anchor.txt"
expect fail "the C anchor printed one of its two lines"

fresh
{ anchor_line plain 0 8388608 0 && anchor_line blocked 0 0 0; } >"$copy/anchor.txt"
expect fail "the C anchor's action[1] twice Rust's"

echo "gates test: all $cases cases as expected"
