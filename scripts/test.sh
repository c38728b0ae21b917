#!/usr/bin/env bash
# Every test: Rust unit tests, lint and format checks, the TypeScript type check, Vitest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== cargo fmt --check"; cargo fmt --all -- --check
echo "== cargo clippy"; cargo clippy --quiet --all-targets -- -D warnings
echo "== cargo test"; cargo test --quiet
echo "== tsc --noEmit"; npx tsc --noEmit -p tsconfig.json
echo "== vitest"
mkdir -p tests/artifacts
status=0
npx vitest run --reporter=default --reporter=json --outputFile=tests/artifacts/vitest.json || status=$?
node -e 'const r=require("./tests/artifacts/vitest.json"); console.log(`vitest: ${r.numPassedTests} passed, ${r.numFailedTests} failed, ${r.numPendingTests} skipped`)' || true
exit $status
