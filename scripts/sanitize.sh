#!/usr/bin/env bash
# Builds the project under AddressSanitizer and UndefinedBehaviorSanitizer (gcc) into
# build-sanitize/ and runs the unit-test suite there (docs/fuzzing.md). The tests that run
# processes against the wall clock in a network namespace (the Python system tests) and the
# install test are left out (the script lists them): under the sanitizers' two- to fivefold
# slowdown their real-time deadlines say nothing about the code. Any sanitizer report fails
# the test that made it. Built -O1 -g1 (line tables for the reports; -O2 -g took over 10
# minutes per Ceres-heavy file on the 2-core machine). $VINE_SANITIZE_JOBS: build jobs (2).
# Usage: scripts/sanitize.sh [ctest options...]     e.g. -R Kinematics
set -euo pipefail
cd "$(dirname "$0")/.."
case ${1-} in -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
./scripts/setup.sh
site=$(ls -d "$PWD"/.venv/lib/python3*/site-packages | head -n 1)
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under __SANITIZE_ADDRESS__ Eigen switches its heap to its own
# aligned malloc (a pointer offset into a bigger block), but Debian's libceres.a was built
# without ASan and keeps glibc's malloc/free; the linker keeps one copy of each inline Eigen
# template, so a block allocated by one was freed by the other ("attempting free on address
# which was not malloc()-ed" in Ceres's covariance SVD, every calibration test). The define
# makes our code allocate as libceres.a does (glibc's, and ASan's, malloc align to 16 bytes).
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_PREFIX_PATH="$site" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" -DVINE_BUILD_BENCH=OFF >/dev/null
cmake --build build-sanitize -j "${VINE_SANITIZE_JOBS:-2}"
# detect_leaks: LCM's and ViSP's own one-time allocations are not ours; leaks are the fuzz
# targets' concern (scripts/fuzz.sh), where each input runs many times.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out: processes against the wall clock in a network namespace, and the install test.
excluded='_udpm$|^launcher_restart_and_log$|^demo_processes|^install_consumer$'
echo "sanitize: left out (real-time deadlines of multi-process runs; the install test):"
ctest --test-dir build-sanitize -N -R "$excluded" | sed -n 's/^ *Test *#[0-9]*: /  /p'
# --timeout 1800: the contact report's test took 556 s alone under the sanitizers and ran past
# 600 s with the suite's other job beside it (docs/fuzzing.md).
ctest --test-dir build-sanitize -j 2 --output-on-failure --timeout 1800 -E "$excluded" "$@"
