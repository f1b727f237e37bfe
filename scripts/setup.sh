#!/usr/bin/env bash
# Installs every dependency of Vine on a fresh Debian 12 machine. Idempotent: packages
# already present are not reinstalled, an existing virtual environment is reused.
#   Debian packages: compilers, CMake, Ninja, ViSP, Ceres, OpenCV, Eigen, GoogleTest,
#                    Google Benchmark, yaml-cpp, CLI11, nlohmann-json, libsodium, TurboJPEG
#                    (libjpeg-turbo: the simulated camera's JPEG), Xvfb, iproute2, a headless JDK
#                    (the build makes a jar of the LCM types for lcm-spy), and ViSP's real image
#                    sequences (visp-images-data: the real-image tracker tests).
#   Into .venv/ from PyPI, pinned in python/requirements.txt: LCM 1.5.3 (Debian's LCM is
#   1.3.1 from 2016: not used), numpy, pandas, matplotlib, mcap, foxglove-sdk, websockets;
#   then the repository's own Python package python/vine_tools (editable).
# Options: --sanitizers also installs clang and libFuzzer (scripts/fuzz.sh, scripts/sanitize.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config python3 python3-venv
  libvisp-dev libceres-dev libopencv-dev libeigen3-dev libgtest-dev libgmock-dev
  libbenchmark-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsodium-dev libturbojpeg0-dev
  xvfb iproute2 openjdk-17-jdk-headless visp-images-data)
for option in "$@"; do
  case $option in
    --sanitizers) packages+=(clang-14 libclang-rt-14-dev libomp-14-dev) ;;  # libomp: ViSP builds with OpenMP
    *) echo "setup.sh: unknown option $option (known: --sanitizers)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Every pinned distribution at its version and vine_tools importable, or (re)install them.
requirements=python/requirements.txt
venv_ready() {
  .venv/bin/python - "$requirements" <<'PY' 2>/dev/null
import sys, importlib.metadata as m
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if line:
        name, version = line.split("==")
        if m.version(name) != version:
            sys.exit(1)
import vine_tools
PY
}
if ! venv_ready; then
  echo "setup: installing $(grep -c '==' "$requirements") pinned PyPI packages and vine_tools into .venv"
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/pip install -q -r "$requirements"
  .venv/bin/pip install -q --no-build-isolation --no-deps -e python
  venv_ready || { echo "setup: .venv is not complete after installing" >&2; exit 1; }
fi
echo "setup: dependencies ready"
