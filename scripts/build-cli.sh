#!/usr/bin/env bash
# Bundles the command line into plain JavaScript for node (build/cli/), so a run does not
# pay for transpiling TypeScript. `--if-stale` rebuilds only when a source is newer.
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/cli/estimate.mjs
if [ "${1:-}" = "--if-stale" ] && [ -f "$out" ] && [ -z "$(find web/src -newer "$out" -type f -print -quit)" ]; then
  exit 0
fi
npx esbuild web/src/cli/estimate.ts --bundle --platform=node --format=esm --target=node20 \
  --outfile="$out" --external:@techstark/opencv-js --log-level=warning
