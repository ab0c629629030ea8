#!/usr/bin/env bash
# The Cortex-M proof: build the firmware for thumbv7em-none-eabihf (M4F, M7)
# and thumbv7m-none-eabi (M3, soft-float), run it on three QEMU boards,
# compare every result line with the host's bit for bit, and print (and
# gate) the budgets: section sizes, peak stack and instructions per call, no
# soft-double routines on the f32 FPU. A failing step stops the script with
# one line starting "embedded proof:".
#
# Compiler: rustup's (the toolchain cargo picks here, with the targets'
# prebuilt core from `rustup target add`), else Debian's rustc-web with
# -Zbuild-std=core. D3PO_EMBEDDED_TOOLCHAIN=rustup or =debian forces one;
# the default, auto, takes rustup when it can add the targets (it cannot
# without rustup or without static.rust-lang.org).
#
# gates-test.sh sources this file (then nothing runs) and feeds the check
# functions doctored copies of a run's logs.
set -euo pipefail
# Without it a command failing inside $(…) does not stop the script: a failed
# firmware build once went on to QEMU's "Could not load kernel".
shopt -s inherit_errexit
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$root/target/embedded-proof"
targets=(thumbv7em-none-eabihf thumbv7m-none-eabi)
boards=(m4f m4f-s m7 m3)
# The C anchor's actions against Rust's, absolute (the actions are O(1)):
# they differ in rounding only (see check_anchor).
anchor_tol=1e-5

die() {
  echo "embedded proof: $*" >&2
  exit 1
}

# -- tools ------------------------------------------------------------------

# Prints rustc's version if it is at least the workspace's rust-version
# (postcard 1.2 needs 1.88 too); else one line and a failure.
rustc_version() { # rustc
  local v need
  need=$(sed -n 's/^rust-version = "\([0-9.]*\)"$/\1/p' "$root/Cargo.toml")
  [[ -n $need ]] || die "no rust-version in $root/Cargo.toml"
  v=$("$1" -V) || die "$1 -V failed"
  v=$(awk '{print $2}' <<<"$v")
  [[ $(printf '%s\n' "$need" "$v" | sort -V | head -n 1) == "$need" ]] ||
    die "$1 is $v; the workspace needs rustc >= $need (rust-version in Cargo.toml)"
  echo "$v"
}

# `apt-get update` first, always: with the image's own lists `install` takes
# what was current when the image was made (rustc-web 1.85 where 1.88 is
# needed; bookworm-security has 1.96 after an update) or files since gone.
apt_install() {
  echo "installing $* (apt-get update first)"
  apt-get update -qq >/dev/null || die "apt-get update failed (needed for $*)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" >/dev/null ||
    die "apt-get install $* failed"
}

# Both targets on the toolchain cargo picks in $here, if that toolchain is
# recent enough; downloads only what is missing (a bounded wait: no answer
# from static.rust-lang.org must not stall CI). Returns non-zero, with the
# reason, if it cannot.
rustup_targets() {
  command -v rustup >/dev/null || {
    echo "rustup not found" >&2
    return 1
  }
  local installed t missing=()
  (rustc_version "$(cd "$here" && rustup which rustc)") >/dev/null || return 1
  installed=$(cd "$here" && rustup target list --installed) || return 1
  for t in "${targets[@]}"; do
    grep -qx "$t" <<<"$installed" || missing+=("$t")
  done
  ((${#missing[@]} == 0)) || (cd "$here" && timeout 300 rustup target add "${missing[@]}") || return 1
}

# Sets toolchain, rustc, cargo, cargo_env, build_std, version; installs what
# is missing from Debian.
tools() {
  local mode=${D3PO_EMBEDDED_TOOLCHAIN:-auto} apt_need=() tool
  case $mode in
    auto | rustup | debian) ;;
    *) die "D3PO_EMBEDDED_TOOLCHAIN=$mode: expected auto, rustup or debian" ;;
  esac
  command -v arm-none-eabi-ld >/dev/null || apt_need+=(binutils-arm-none-eabi)
  command -v qemu-system-arm >/dev/null || apt_need+=(qemu-system-arm)
  # The C anchor's compiler: 49 MB, 8 s to install after the update.
  command -v arm-none-eabi-gcc >/dev/null || apt_need+=(gcc-arm-none-eabi)
  if [[ $mode != debian ]] && rustup_targets; then
    toolchain=rustup
    rustc=$(cd "$here" && rustup which rustc)
    cargo=$(cd "$here" && rustup which cargo)
    cargo_env=()
    build_std=()
  elif [[ $mode == rustup ]]; then
    die "rustup cannot build the firmware (above), and D3PO_EMBEDDED_TOOLCHAIN=rustup"
  else
    [[ $mode == debian ]] || echo "rustup cannot be used (above): Debian's rustc-web instead"
    toolchain=debian
    rustc=/usr/bin/rustc
    cargo=/usr/bin/cargo
    # rustc-web, cargo-web and rust-web-src are one source package, so the
    # core that build-std compiles matches the compiler; Debian ships no
    # prebuilt core for these targets. build-std is unstable: RUSTC_BOOTSTRAP.
    cargo_env=(RUSTC_BOOTSTRAP=1)
    build_std=(-Zbuild-std=core)
    # An installed but older rustc-web is upgraded by the same install.
    if ! [[ -x $rustc && -x $cargo && -d /usr/lib/rustlib/src/rust/library ]] ||
      ! (rustc_version "$rustc") >/dev/null 2>&1; then
      apt_need+=(rustc-web cargo-web rust-web-src)
    fi
  fi
  ((${#apt_need[@]} == 0)) || apt_install "${apt_need[@]}"
  for tool in arm-none-eabi-ld arm-none-eabi-size arm-none-eabi-nm arm-none-eabi-gcc qemu-system-arm; do
    command -v "$tool" >/dev/null || die "$tool not found after installing"
  done
  if [[ $toolchain == debian && ! -d /usr/lib/rustlib/src/rust/library ]]; then
    die "rust-web-src installed no /usr/lib/rustlib/src/rust/library"
  fi
  version=$(rustc_version "$rustc")
  echo "compiler: $toolchain, $rustc $version"
}

# -- builds and runs ----------------------------------------------------------

build() { # target profile target-dir [cargo flags]
  (cd "$here" && env "${cargo_env[@]}" RUSTC="$rustc" "$cargo" build --quiet --locked \
    --target "$1" --profile "$2" --target-dir "$3" "${build_std[@]}" "${@:4}") ||
    die "firmware build failed: --target $1 --profile $2${4:+ ${*:4}} ($toolchain rustc $version; its errors above)"
}

# name machine cpu firmware: the log is $out/name.txt, checked by check_log.
qemu() {
  local rc=0
  timeout 120 qemu-system-arm -machine "$2" -cpu "$3" -nographic -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$4" \
    >"$out/$1.txt" 2>"$out/$1.stderr" || rc=$?
  ((rc != 124)) || die "$1: QEMU timed out after 120 s ($4)"
  ((rc == 0)) || die "$1: QEMU exited with $rc ($4): $(head -n 1 "$out/$1.stderr")"
  check_log "$1"
}

# -- checks (on the logs in $out; gates-test.sh calls them too) ---------------

# The host is the reference, so its own lines must be right: a model whose
# checksum did not match once made host and boards agree on one error line
# per model, and 22 of the 31 lines passed as "bit-identical". Sets `lines`.
check_host() {
  local line
  if line=$(grep -m 1 'unexpected' "$out/expected.txt"); then
    die "the host printed an unexpected result: $line"
  fi
  lines=$(grep -c '^=' "$out/expected.txt") || die "the host printed no result line"
}

check_log() { # name
  local line
  if line=$(grep -m 1 'unexpected' "$out/$1.txt"); then
    die "$1: unexpected result: $line"
  fi
}

# Every one of the host's result lines, nothing else, bit for bit.
check_board() { # name label
  check_log "$1"
  if ! diff -u "$out/expected.txt" <(grep '^=' "$out/$1.txt") >"$out/$1.diff"; then
    head -n 40 "$out/$1.diff" >&2
    die "$1: $(grep -c '^=' "$out/$1.txt") result lines, not the host's $lines bit for bit (diff: $out/$1.diff)"
  fi
  echo "$1 ($2): all $lines result lines bit-identical to the host"
}

# The footprint build prints one line: the host's act_with on Building-9d.
check_footprint() {
  local want got
  check_log footprint
  want=$(grep '^= building9d act_with ' "$out/expected.txt") || die "the host printed no building9d act_with line"
  got=$(grep '^=' "$out/footprint.txt") || die "footprint: no result line"
  [[ $got == "$want" ]] || die "footprint: its result is not the host's building9d act_with: $got"
  echo "footprint (mps2-an386, opt s, load + act_with only): bit-identical to the host"
}

# The C anchor's first three actions against Rust's act_with. Not bit for
# bit: anchor.c normalises the observation with a correctly rounded sqrt and
# a division, d3po-infer with its own inverse square root and a product
# (its plain and blocked kernels print the same bits, 3df8f4d9 where Rust
# has 3df8f4e8: 15 and 26 ulp, at most 1.1e-7 apart). anchor_tol is 90 times
# that; a wrong layer, activation or weight order is no rounding difference.
check_anchor() {
  local said
  said=$(awk -v tol="$anchor_tol" '
    # IEEE single from 8 hex digits (mawk has no strtonum).
    function f32(h,   u, i, s, e, m) {
      if (length(h) != 8 || h ~ /[^0-9a-f]/) return "none"
      u = 0
      for (i = 1; i <= 8; i++) u = u * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
      s = u >= 2^31 ? -1 : 1; if (u >= 2^31) u -= 2^31
      e = int(u / 2^23); m = u - e * 2^23
      if (e == 255) return "none"
      return e ? s * (1 + m / 2^23) * 2^(e - 127) : s * m * 2^-149
    }
    FNR == NR { if ($1 == "=" && $2 == "building9d" && $3 == "act_with") for (k = 0; k < 3; k++) r[k] = f32($(4 + k)); next }
    /^C (plain|blocked) +act: / {
      n++
      for (k = 0; k < 3; k++) {
        c = f32($(NF - 2 + k))
        if (c == "none" || r[k] == "" || r[k] == "none") {
          printf "embedded proof: C anchor (%s): action[%d] is not a number next to Rust'"'"'s\n", $2, k
          bad = 1; continue
        }
        d = c - r[k]; if (d < 0) d = -d
        if (d > worst) worst = d
        if (!(d <= tol)) {
          printf "embedded proof: C anchor (%s): action[%d] = %.9g, Rust %.9g: more than %g apart\n", $2, k, c, r[k], tol
          bad = 1
        }
      }
    }
    END {
      if (n != 2) { print "embedded proof: C anchor printed " n + 0 " of its 2 result lines"; exit 1 }
      if (bad) exit 1
      printf "C anchor: plain and blocked action[0..3] within %g of Rust'"'"'s (largest difference %.2g)\n", tol, worst
    }' "$out/expected.txt" "$out/anchor.txt") || {
    echo "$said" >&2
    exit 1
  }
  echo "$said"
}

# What the README and docs/BENCHMARKS.md promise, on every board. A gate
# whose line is missing fails: a board that printed no budget line once
# skipped them all. Needs fp_text and fp_builtins (see main).
gate_budgets() {
  local logs=() b
  for b in "${boards[@]}"; do logs+=("$out/$b.txt"); done
  awk -v text="$fp_text" -v builtins="$fp_builtins" -v boards="${boards[*]}" '
    function fail(m) { print "embedded proof: " m; bad = 1 }
    FNR == NR { if (/^= building9d dims /) macs = $NF; next }
    FNR == 1 { board = FILENAME; sub(/.*\//, "", board); sub(/\.txt$/, "", board) }
    /^budget / {
      if (NF != 7 || $4 != "instructions" || $6 != "stack" || $5 !~ /^[0-9]+$/ || $7 !~ /^[0-9]+$/)
        fail(board ": malformed budget line: " $0)
      key = $2 " " $3; if (!(key in seen)) { seen[key] = 1; keys[++nk] = key }
      have[board, key] = 1; ins[board, key] = $5; st[board, key] = $7
    }
    END {
      nb = split(boards, b, " ")
      # Every board measures every call, the gated ones with a count.
      for (i = 1; i <= nb; i++) {
        for (k = 1; k <= nk; k++) if (!((b[i], keys[k]) in have)) fail(b[i] ": no budget line for " keys[k])
        for (k = 1; k <= 2; k++) {
          key = k == 1 ? "building9d act_with" : "building9d act"
          if (!((b[i], key) in have)) fail(b[i] ": no budget line for " key)
          else if (ins[b[i], key] == 0) fail(b[i] ": " key " measured 0 instructions")
        }
      }
      if (bad) exit 1
      for (i = 1; i <= nb; i++) {
        if (st[b[i], "building9d act_with"] > 1024)
          fail("act_with stack " st[b[i], "building9d act_with"] " B > 1 KiB on " b[i])
        # `act` makes its 3,328-byte Scratch; more than 1 KiB on top is a copy of it.
        if (st[b[i], "building9d act"] > 3328 + 1024)
          fail("act stack " st[b[i], "building9d act"] " B > Scratch + 1 KiB on " b[i])
      }
      # Regression guard at 3.47 (the issue'"'"'s target, 2.5, is not met).
      if (!(macs > 0)) fail("the host printed no building9d multiply-adds")
      else if (ins["m4f", "building9d act_with"] > 3.6 * macs)
        fail("M4F act_with " ins["m4f", "building9d act_with"] " instructions > 3.6 per multiply-add")
      if (!(text ~ /^[0-9]+$/ && builtins ~ /^[0-9]+$/)) fail("no .text size for the footprint build")
      else if (text - builtins > 15360)
        fail("footprint .text " text " B less compiler_builtins " builtins " B = " text - builtins " B > 15 KiB at opt-level s")
      exit bad
    }' "$out/expected.txt" "${logs[@]}" >&2 || exit 1
  echo "budget gates: every board measured every call; stack, instructions and .text within budget"
}

# -- the proof ------------------------------------------------------------------

main() {
  local t_start=$SECONDS t0 b sizes fp_sizes syms soft_double logs=()
  mkdir -p "$out"
  tools

  # host: the same cases.rs with std, d3po-infer's example (its dependencies
  # only; same profile as `cargo test`)
  cd "$root"
  cargo run --quiet --profile test -p d3po-infer --example embedded_fixture >"$out/expected.txt" ||
    die "the host example failed (cargo run -p d3po-infer --example embedded_fixture)"
  check_host

  t0=$SECONDS
  build thumbv7em-none-eabihf release "$out"
  build thumbv7em-none-eabihf small "$out"
  build thumbv7m-none-eabi release "$out"
  # Its own target dir: another feature set would rebuild the firmware each run.
  build thumbv7em-none-eabihf small "$out/footprint" --features footprint
  local fw_hf=$out/thumbv7em-none-eabihf/release/d3po-embedded-proof
  local fw_hf_s=$out/thumbv7em-none-eabihf/small/d3po-embedded-proof
  local fw_m3=$out/thumbv7m-none-eabi/release/d3po-embedded-proof
  local fw_fp=$out/footprint/thumbv7em-none-eabihf/small/d3po-embedded-proof
  echo "firmware builds: $((SECONDS - t0)) s"

  qemu m4f mps2-an386 cortex-m4 "$fw_hf"
  check_board m4f "mps2-an386, opt 3"
  qemu m4f-s mps2-an386 cortex-m4 "$fw_hf_s"
  check_board m4f-s "mps2-an386, opt s"
  qemu m7 mps2-an500 cortex-m7 "$fw_hf"
  check_board m7 "mps2-an500, opt 3"
  qemu m3 lm3s6965evb cortex-m3 "$fw_m3"
  check_board m3 "lm3s6965evb, opt 3, soft-float"
  qemu footprint mps2-an386 cortex-m4 "$fw_fp"
  check_footprint

  echo
  echo "section sizes in bytes (.rodata holds the three models, 54 KiB; footprint: only Building-9d's 33 KiB)"
  printf '%-9s %8s %8s %6s\n' build .text .rodata .bss
  for b in "m4f:$fw_hf" "m4f-s:$fw_hf_s" "m3:$fw_m3" "footprint:$fw_fp"; do
    sizes=$(arm-none-eabi-size -A "${b#*:}") || die "arm-none-eabi-size failed on ${b#*:}"
    awk -v n="${b%%:*}" '
      $1==".text"{t=$2} $1==".rodata"{r=$2} $1==".bss"{s=$2}
      END{printf "%-9s %8d %8d %6d\n", n, t, r, s}' <<<"$sizes"
  done
  fp_sizes=$(arm-none-eabi-size -A "$fw_fp") || die "arm-none-eabi-size failed on $fw_fp"
  fp_text=$(awk '$1==".text"{print $2}' <<<"$fp_sizes")
  [[ $fp_text =~ ^[0-9]+$ ]] || die "no .text section in $fw_fp"
  # compiler_builtins' memory and 64-bit division routines are sized by how
  # the toolchain built them, not by d3po-infer: 1.1 KB where build-std
  # compiles them at opt-level s, 2.1 KB as rustup ships them (opt 3). The
  # .text budget is on the rest (14.5 KB either way).
  syms=$(arm-none-eabi-nm -S -t d "$fw_fp") || die "arm-none-eabi-nm failed on $fw_fp"
  fp_builtins=$(awk '$3 ~ /^[tTwW]$/ && ($4 ~ /17compiler_builtins/ || $4 ~ /^(__aeabi_|__udivmoddi4$|mem(cpy|set|cmp|move)$)/) {
    s += $2 } END { print s + 0 }' <<<"$syms")
  echo "footprint .text less compiler_builtins' routines ($fp_builtins B): $((fp_text - fp_builtins)) B (budget 15 KiB)"
  echo
  echo "instructions per call (SysTick at -icount shift=0) / painted peak stack in bytes:"
  for b in "${boards[@]}"; do logs+=("$out/$b.txt"); done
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
      k="building9d act_with"
      if (macs["building9d"] > 0 && (("m4f", k) in ins))
        printf "M4F act_with on building9d: %.2f instructions per multiply-add (%d multiply-adds)\n",
          ins["m4f", k] / macs["building9d"], macs["building9d"]
    }' "${logs[@]}" | tee "$out/budgets.txt"

  # The C anchor (anchor/anchor.c): the same network in plain C, same QEMU.
  echo
  arm-none-eabi-gcc -O3 -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -nostdlib \
    -ffreestanding -Wall -Wextra -Werror -T "$here/anchor/anchor.ld" -Wa,-I"$here/models" \
    "$here/anchor/anchor.c" "$here/anchor/anchor.S" -lgcc -o "$out/anchor.elf" ||
    die "C anchor: arm-none-eabi-gcc failed"
  qemu anchor mps2-an386 cortex-m4 "$out/anchor.elf"
  # anchor.c writes with SYS_WRITE0, which QEMU puts on its stderr.
  cat "$out/anchor.stderr" >>"$out/anchor.txt"
  cat "$out/anchor.txt"
  check_anchor

  syms=$(arm-none-eabi-nm "$fw_hf" "$fw_hf_s" "$fw_fp") || die "arm-none-eabi-nm failed"
  soft_double=$(grep -E ' (__aeabi_d|__[a-z]*df[23]|__extendsfdf2|__truncdfsf2|__fix[a-z]*df|__float[a-z]*df)' <<<"$syms" || true)
  if [[ -n $soft_double ]]; then
    echo "$soft_double" >&2
    die "soft-double routines linked on the f32 FPU build (above)"
  fi
  echo "no soft-double routines in the thumbv7em-none-eabihf builds"
  gate_budgets
  echo "embedded proof: OK ($toolchain rustc $version, $((SECONDS - t_start)) s)"
}

# Sourced (gates-test.sh): only the functions.
[[ ${BASH_SOURCE[0]} != "$0" ]] || main "$@"
