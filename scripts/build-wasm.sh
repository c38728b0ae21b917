#!/usr/bin/env bash
# Builds the Rust core for wasm32 twice and generates the JS glue: web/src/wasm/pkg for the
# browser (the engine only) and web/src/wasm/pkg-tools for the command line, the tests and
# the benchmarks (the engine plus the synthetic scene generator). Same engine code in both.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/wasm-bindgen-version.sh
build() { # features, out dir
  cargo build --quiet --release --target wasm32-unknown-unknown -p dlo-core --no-default-features ${1:+--features "$1"}
  "$WASM_BINDGEN" --target web --out-dir "$2" --out-name dlo_core target/wasm32-unknown-unknown/release/dlo_core.wasm
}
build "" web/src/wasm/pkg
build synthetic web/src/wasm/pkg-tools
