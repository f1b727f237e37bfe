#!/usr/bin/env bash
# The README's test command: sets up, builds and runs every test (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
