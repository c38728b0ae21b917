# Sourced by the build scripts: the wasm-bindgen version the crate locks, and where its CLI lives.
WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/ {getline; gsub(/version = |"/, ""); print; exit}' Cargo.lock)
WASM_BINDGEN_ROOT="${DLO_TOOLS_DIR:-$HOME/.cache/dlo-shape}/wasm-bindgen-$WASM_BINDGEN_VERSION"
WASM_BINDGEN="$WASM_BINDGEN_ROOT/bin/wasm-bindgen"
export WASM_BINDGEN_VERSION WASM_BINDGEN_ROOT WASM_BINDGEN
