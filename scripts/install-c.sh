#!/usr/bin/env bash
# Builds libd3po (release) and installs the C artefacts under PREFIX:
#   PREFIX/lib/libd3po.a, PREFIX/lib/libd3po.so, PREFIX/include/d3po.h,
#   PREFIX/lib/pkgconfig/d3po.pc
# usage: scripts/install-c.sh PREFIX        (e.g. /usr/local or ~/.local)
set -euo pipefail
prefix=${1:?usage: scripts/install-c.sh PREFIX}
cd "$(dirname "$0")/.."
cargo build --release -p d3po-ffi
target=${CARGO_TARGET_DIR:-target}/release
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
mkdir -p "$prefix/lib/pkgconfig" "$prefix/include"
install -m 644 "$target/libd3po.a" "$prefix/lib/"
install -m 755 "$target/libd3po.so" "$prefix/lib/"
install -m 644 include/d3po.h "$prefix/include/"
sed -e "s|@PREFIX@|$prefix|" -e "s|@VERSION@|$version|" include/d3po.pc.in \
    > "$prefix/lib/pkgconfig/d3po.pc"
echo "installed libd3po $version under $prefix"
echo "link: cc app.c \$(PKG_CONFIG_PATH=$prefix/lib/pkgconfig pkg-config --cflags --libs d3po)"
