#!/usr/bin/env bash
# Configures and builds Vine into build/ (executables in build/bin/). Runs setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
site=$(ls -d "$PWD"/.venv/lib/python3*/site-packages | head -n 1)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$site" "$@"
cmake --build build -j "$(nproc)"
