#!/usr/bin/env bash
# Regenerates include/d3po.h from d3po-ffi with cbindgen (as a library, via the
# crate's `header` test, so no cbindgen binary is needed).
set -euo pipefail
cd "$(dirname "$0")/.."
D3PO_BLESS=1 cargo test -q -p d3po-ffi --test header
echo "wrote include/d3po.h"
