#!/usr/bin/env bash
# Installs everything the build needs, idempotently: the pinned Rust toolchain with
# the wasm32 target, wasm-bindgen-cli at exactly the crate's version (outside the
# clone, so every clone reuses it), the npm packages, and the WASM core itself.
set -euo pipefail
cd "$(dirname "$0")/.."

rustup show active-toolchain >/dev/null 2>&1 || true
# rust-toolchain.toml names the channel and target; this installs whatever is missing.
rustup toolchain install >/dev/null 2>&1 || rustup toolchain install "$(sed -n 's/^channel = "\(.*\)"/\1/p' rust-toolchain.toml)"
rustup target add wasm32-unknown-unknown >/dev/null

source scripts/wasm-bindgen-version.sh
if ! "$WASM_BINDGEN" --version 2>/dev/null | grep -q " $WASM_BINDGEN_VERSION\$"; then
  echo "setup: installing wasm-bindgen-cli $WASM_BINDGEN_VERSION into $WASM_BINDGEN_ROOT (one-off, several minutes)"
  cargo install wasm-bindgen-cli --version "=$WASM_BINDGEN_VERSION" --root "$WASM_BINDGEN_ROOT"
fi

if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "setup: npm ci"
  npm ci --no-audit --no-fund
fi

bash scripts/build-wasm.sh
bash scripts/build-cli.sh

# Debian's chromium for the browser tests (playwright-core drives it; no browser download).
if ! command -v chromium >/dev/null 2>&1; then
  echo "setup: installing Debian's chromium for the browser tests"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
