#!/usr/bin/env bash
# The Cortex-M proof: build the firmware for thumbv7em-none-eabihf (M4F, M7)
# and thumbv7m-none-eabi (M3, soft-float) with Debian's rustc-web and
# build-std, run it on three QEMU boards, compare every result line with the
# host's bit for bit, and print (and gate) the budgets: section sizes, peak
# stack and instructions per call, no soft-double routines on the f32 FPU.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$root/target/embedded-proof"
mkdir -p "$out"

# -- tools: Debian packages only (rustc-web, cargo-web and rust-web-src are one
# source package, so the core library build-std compiles matches the compiler)
need=()
[[ -x /usr/bin/rustc && -x /usr/bin/cargo && -d /usr/lib/rustlib/src/rust/library ]] ||
  need+=(rustc-web cargo-web rust-web-src)
command -v arm-none-eabi-ld >/dev/null || need+=(binutils-arm-none-eabi)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
if ((${#need[@]})); then
  echo "installing ${need[*]}"
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null 2>&1 ||
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${need[@]}"; }
fi

# -- host: the same cases.rs with std, an example of d3po-infer (its own
# dependencies only: the root package's pulled in d3po-train, ≈ 20 min to
# build for this step; same profile as `cargo test`)
cd "$root"
cargo run --quiet --profile test -p d3po-infer --example embedded_fixture > "$out/expected.txt"

# -- firmware: rustup's cargo would look for rust-src in its own toolchain, so
# Debian's cargo and rustc; core is built once per target and kept in $out.
build() { # target profile target-dir [cargo flags]
  (cd "$here" && RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc RUSTC_BOOTSTRAP=1 \
    /usr/bin/cargo build --quiet --locked --target "$1" --profile "$2" --target-dir "$3" "${@:4}")
  echo "$3/$1/$2/d3po-embedded-proof"
}
t0=$SECONDS
fw_hf=$(build thumbv7em-none-eabihf release "$out")
fw_hf_s=$(build thumbv7em-none-eabihf small "$out")
fw_m3=$(build thumbv7m-none-eabi release "$out")
# Its own target dir: another feature set would rebuild the firmware each run.
fw_fp=$(build thumbv7em-none-eabihf small "$out/footprint" --features footprint)
echo "firmware builds: $((SECONDS - t0)) s"

fail=0
# -- run: board machine cpu firmware label
run() {
  local log="$out/$1.txt"
  timeout 120 qemu-system-arm -machine "$2" -cpu "$3" -nographic -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$4" > "$log" ||
    { echo "$1: QEMU failed or timed out" >&2; fail=1; return; }
  if diff -u "$out/expected.txt" <(grep '^=' "$log") > "$out/$1.diff"; then
    echo "$1 ($2, $5): $(grep -c '^=' "$log") result lines bit-identical to the host"
  else
    echo "$1: FAILED, results differ from the host:" >&2; cat "$out/$1.diff" >&2; fail=1
  fi
}
run m4f mps2-an386 cortex-m4 "$fw_hf" "opt 3"
run m4f-s mps2-an386 cortex-m4 "$fw_hf_s" "opt s"
run m7 mps2-an500 cortex-m7 "$fw_hf" "opt 3"
run m3 lm3s6965evb cortex-m3 "$fw_m3" "opt 3, soft-float"
# The footprint build prints a subset of the lines (one act_with).
timeout 60 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$fw_fp" > "$out/footprint.txt" ||
  { echo "footprint: QEMU failed or timed out" >&2; fail=1; }
if grep -q '^=' "$out/footprint.txt" && ! grep '^=' "$out/footprint.txt" | grep -Fxvq -f "$out/expected.txt"; then
  echo "footprint (mps2-an386, opt s, load + act_with only): bit-identical to the host"
else
  echo "footprint: FAILED, its act_with differs from the host" >&2; cat "$out/footprint.txt" >&2; fail=1
fi

# -- budgets
echo
echo "section sizes in bytes (.rodata holds the three models, 54 KiB; footprint: only Building-9d's 33 KiB)"
printf '%-9s %8s %8s %6s\n' build .text .rodata .bss
for b in "m4f:$fw_hf" "m4f-s:$fw_hf_s" "m3:$fw_m3" "footprint:$fw_fp"; do
  arm-none-eabi-size -A "${b#*:}" | awk -v n="${b%%:*}" '
    $1==".text"{t=$2} $1==".rodata"{r=$2} $1==".bss"{s=$2}
    END{printf "%-9s %8d %8d %6d\n", n, t, r, s}'
done
echo
echo "instructions per call (SysTick at -icount shift=0) / painted peak stack in bytes:"
awk '
  FNR==1 { board=FILENAME; sub(/.*\//, "", board); sub(/\.txt$/, "", board); boards[++nb]=board }
  /^= .* multiply-adds/ { macs[$2]=$NF }
  /^budget/ { key=$2" "$3; if (!(key in seen)) { seen[key]=1; keys[++nk]=key }
              ins[board, key]=$5; st[board, key]=$7 }
  END {
    printf "%-24s", "call"; for (b=1; b<=nb; b++) printf " %16s", boards[b]; print ""
    for (k=1; k<=nk; k++) {
      printf "%-24s", keys[k]
      for (b=1; b<=nb; b++) printf " %9s / %4s", ins[boards[b], keys[k]], st[boards[b], keys[k]]
      print ""
    }
    printf "M4F act_with on building9d: %.2f instructions per multiply-add (%d multiply-adds)\n",
      ins["m4f", "building9d act_with"] / macs["building9d"], macs["building9d"]
  }' "$out/m4f.txt" "$out/m4f-s.txt" "$out/m7.txt" "$out/m3.txt" | tee "$out/budgets.txt"

# -- the C anchor (anchor/anchor.c, same network and QEMU), if gcc is installed
# (`apt-get install gcc-arm-none-eabi`; not installed here, to keep CI short)
if command -v arm-none-eabi-gcc >/dev/null; then
  arm-none-eabi-gcc -O3 -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -nostdlib \
    -ffreestanding -Wall -Wextra -Werror -T "$here/anchor/anchor.ld" -Wa,-I"$here/models" \
    "$here/anchor/anchor.c" "$here/anchor/anchor.S" -lgcc -o "$out/anchor.elf"
  timeout 60 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$out/anchor.elf" ||
    { echo "C anchor: QEMU failed" >&2; fail=1; }
fi

# -- gates: what the README and docs/BENCHMARKS.md promise
soft_double=$(arm-none-eabi-nm "$fw_hf" "$fw_hf_s" "$fw_fp" | grep -E ' (__aeabi_d|__[a-z]*df[23]|__extendsfdf2|__truncdfsf2|__fix[a-z]*df|__float[a-z]*df)' || true)
if [[ -n $soft_double ]]; then
  echo "FAILED: soft-double routines linked on the f32 FPU build:" >&2; echo "$soft_double" >&2; fail=1
else
  echo "no soft-double routines in the thumbv7em-none-eabihf builds"
fi
awk -v text="$(arm-none-eabi-size -A "$fw_fp" | awk '$1==".text"{print $2}')" '
  /^budget building9d act_with/ { if ($7 > 1024) { print "FAILED: act_with stack " $7 " B > 1 KiB in " FILENAME; bad=1 } }
  # `act` makes its 3,328-byte Scratch; more than 1 KiB on top is a copy of it.
  /^budget building9d act / { if ($7 > 3328 + 1024) { print "FAILED: act stack " $7 " B > Scratch + 1 KiB in " FILENAME; bad=1 } }
  # Regression guard at today'"'"'s figure (27.8 k): the issue'"'"'s target, 2.5 (20 k), is not met.
  FILENAME ~ /m4f.txt$/ && /^budget building9d act_with/ {
    if ($5 > 3.6 * 8000) { print "FAILED: M4F act_with " $5 " instructions > 3.6 per multiply-add"; bad=1 } }
  END { if (text > 16384) { print "FAILED: footprint .text " text " B > 16 KiB at opt-level s"; bad=1 }
        exit bad }' "$out/m4f.txt" "$out/m4f-s.txt" "$out/m7.txt" "$out/m3.txt" >&2 || fail=1
if ((fail)); then echo "embedded proof: FAILED" >&2; exit 1; fi
echo "embedded proof: OK"
