#!/usr/bin/env bash
# Fuzzes every target of fuzz/seeds.txt with libFuzzer under AddressSanitizer and
# UndefinedBehaviorSanitizer, for a short budget each (docs/fuzzing.md).
# Usage: scripts/fuzz.sh [--seconds N] [TARGET...]      (default: 30 s for every target)
#   build-fuzz/               the clang build of the project, every library instrumented
#   build-fuzz/corpus/T/      the inputs libFuzzer kept for T (grows from run to run)
#   build-fuzz/findings/T/    inputs that crashed, leaked or hung T; once fixed, copy one into
#                             fuzz/corpus/T so that ctest (fuzz_seeds_T) replays it for ever
#   build-fuzz/logs/T.log     libFuzzer's output
# Exit status: 0 nothing found, 1 findings (the targets are listed), 2 bad usage.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=30
targets=()
while (($#)); do
  case $1 in
    --seconds) [[ ${2-} =~ ^[0-9]+$ ]] || { echo "fuzz.sh: --seconds needs a whole number" >&2; exit 2; }
               seconds=$2; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
known=($(grep -o '^[a-z][a-z0-9_]*' fuzz/seeds.txt))
((${#targets[@]})) || targets=("${known[@]}")
for t in "${targets[@]}"; do
  [[ " ${known[*]} " == *" $t "* ]] || { echo "fuzz.sh: no fuzz target named $t (known: ${known[*]})" >&2; exit 2; }
done

./scripts/setup.sh --sanitizers
site=$(ls -d "$PWD"/.venv/lib/python3*/site-packages | head -n 1)
instrument="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_C_FLAGS="$instrument" -DCMAKE_CXX_FLAGS="$instrument" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DVINE_FUZZ_ENGINE=libfuzzer -DVINE_BUILD_TESTS=OFF -DVINE_BUILD_BENCH=OFF -DCMAKE_PREFIX_PATH="$site" >/dev/null
cmake --build build-fuzz --target vine_fuzz_seeds "${targets[@]/#/fuzz_}"
build-fuzz/bin/vine_fuzz_seeds build-fuzz/seeds data/logs/*.lcmlog

# libFuzzer takes corpus directories (a file argument would only be run once), so every
# seed named in seeds.txt is copied into the target's seed folder first.
seed_paths() { grep "^$1\( \|$\)" fuzz/seeds.txt | cut -s -d' ' -f2-; }
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
found=()
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/seeds/$t" "build-fuzz/corpus/$t" "build-fuzz/findings/$t" build-fuzz/logs
  for path in $(seed_paths "$t"); do
    if [ -d "$path" ]; then cp "$path"/* "build-fuzz/seeds/$t/"; else cp "$path" "build-fuzz/seeds/$t/"; fi
  done
  [ -d "fuzz/corpus/$t" ] && cp "fuzz/corpus/$t"/* "build-fuzz/seeds/$t/"
  log="build-fuzz/logs/$t.log"
  if build-fuzz/bin/fuzz_"$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="build-fuzz/findings/$t/" "build-fuzz/corpus/$t" "build-fuzz/seeds/$t" >"$log" 2>&1; then
    status=ok
  else
    status=FOUND
    found+=("$t")
  fi
  runs=$(grep -o 'Done [0-9]* runs' "$log" | grep -o '[0-9]*' || echo "?")
  coverage=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*' || echo "?")
  printf 'fuzz %-28s %-5s %10s runs in %s s, %s edges covered, corpus %s inputs\n' "$t" "$status" "$runs" \
    "$seconds" "$coverage" "$(ls "build-fuzz/corpus/$t" | wc -l)"
done
if ((${#found[@]})); then
  echo "fuzz: findings in ${found[*]}: see build-fuzz/findings/<target>/ and build-fuzz/logs/<target>.log" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, nothing found in ${seconds} s each"
