#!/usr/bin/env bash
# Builds the Rust core for wasm32 and generates the JS glue used by both the CLI and the browser.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/wasm-bindgen-version.sh
cargo build --quiet --release --target wasm32-unknown-unknown -p dlo-core
"$WASM_BINDGEN" --target web --out-dir web/src/wasm/pkg --out-name dlo_core \
  target/wasm32-unknown-unknown/release/dlo_core.wasm
