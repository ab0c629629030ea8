#!/usr/bin/env bash
# The no_std proof: build the #![no_std] staticlib (own panic handler,
# panic = "abort"), link it into a -nostdlib -ffreestanding C program, run it,
# and compare its action with the one std Rust computes for the same model.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$root/target/nostd-proof"
mkdir -p "$out"
cd "$root"
# Same profile as `cargo test`, so its dependencies are already built.
cargo run --quiet --profile test --example nostd_fixture -- "$out/model.d3po" > "$out/expected.txt"
D3PO_PROOF_MODEL="$out/model.d3po" cargo build --quiet --release \
  --manifest-path "$here/Cargo.toml" --target-dir "$out/cargo"
lib="$out/cargo/release/libd3po_nostd_proof.a"
gcc -static -nostdlib -ffreestanding -fno-builtin -fno-tree-loop-distribute-patterns \
  -fno-stack-protector -fno-pie -no-pie -O2 -o "$out/proof" "$here/main.c" "$lib" -Wl,--gc-sections
"$out/proof" > "$out/actual.txt"
if ! diff -u "$out/expected.txt" "$out/actual.txt"; then
  echo "no_std proof: FAILED (freestanding action differs from std)" >&2
  exit 1
fi
echo "no_std proof: OK — freestanding binary ($(stat -c %s "$out/proof") bytes, no libc) printed:"
cat "$out/actual.txt"
