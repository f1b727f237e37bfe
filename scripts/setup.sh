#!/usr/bin/env bash
# Installs every dependency of Vine on a fresh Debian 12 machine. Idempotent: packages
# already present are not reinstalled, an existing virtual environment is reused.
#   Debian packages: compilers, CMake, Ninja, ViSP, Ceres, OpenCV, Eigen, GoogleTest,
#                    Google Benchmark, yaml-cpp, CLI11, nlohmann-json, libsodium, Xvfb, iproute2.
#   LCM 1.5.3 from PyPI into .venv/ (Debian's LCM is 1.3.1 from 2016: not used).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config python3 python3-venv
  libvisp-dev libceres-dev libopencv-dev libeigen3-dev libgtest-dev libgmock-dev
  libbenchmark-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsodium-dev xvfb iproute2)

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

LCM_VERSION=1.5.3
# The installed distribution's version (the lcm module itself has no __version__).
if ! .venv/bin/python -c "import lcm, sys, importlib.metadata as m; sys.exit(0 if m.version('lcm') == '$LCM_VERSION' else 1)" 2>/dev/null; then
  echo "setup: installing LCM $LCM_VERSION into .venv"
  python3 -m venv .venv
  .venv/bin/pip install -q "lcm==$LCM_VERSION"
fi
echo "setup: dependencies ready"
