#!/usr/bin/env bash
# Builds the project under AddressSanitizer and UndefinedBehaviorSanitizer (gcc) into
# build-sanitize/ and runs the unit-test suite there (docs/fuzzing.md). The tests that run
# processes against the wall clock in a network namespace (the Python system tests) and the
# install test are left out: under the sanitizers' two- to fivefold slowdown their real-time
# deadlines say nothing about the code. Any sanitizer report fails the test that made it.
# Usage: scripts/sanitize.sh [ctest options...]     e.g. -R Kinematics
set -euo pipefail
cd "$(dirname "$0")/.."
case ${1-} in -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
./scripts/setup.sh
site=$(ls -d "$PWD"/.venv/lib/python3*/site-packages | head -n 1)
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_PREFIX_PATH="$site" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" -DVINE_BUILD_BENCH=OFF >/dev/null
cmake --build build-sanitize -j "$(nproc)"
# detect_leaks: LCM's and ViSP's own one-time allocations are not ours; leaks are the fuzz
# targets' concern (scripts/fuzz.sh), where each input runs many times.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-sanitize -j "$(nproc)" --output-on-failure --timeout 600 \
  -E '_udpm$|^launcher_restart_and_log$|^demo_processes|^install_consumer$' "$@"
