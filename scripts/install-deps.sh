#!/usr/bin/env bash
# Installs every Debian package dener needs to build, test and run, non-interactively.
# Idempotent: packages already present are left as they are. Run as root (or via sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # core
  libeigen3-dev libnanoflann-dev zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # CLI and config files
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  # dener keystore (DDS Security keys, certificates, signed governance and permissions)
  libssl-dev openssl
  # front ends
  libopencv-dev cyclonedds-dev cyclonedds-tools
  # bindings and plots
  python3 python3-numpy python3-pytest python3-matplotlib
  # the Python package's install test (pip install, offline, into a venv) and its type check
  python3-pip python3-setuptools python3-wheel python3-venv python3-mypy
  # the Python conformance tests (PettingZoo/Gymnasium/MPE2 from ../shared/thirdparty need these),
  # env copies with cloudpickle, and render_mode="human"'s window (pygame)
  python3-cloudpickle python3-typing-extensions python3-pygame
  cargo rustc  # bindings/rust: Debian 12 has rustc 1.63, which the crates are written for
  # ABI check
  abigail-tools
  # fuzzing (scripts/fuzz.sh, preset fuzz): clang++-14 and its libFuzzer/sanitizer runtimes
  clang-14 libclang-rt-14-dev
  # dener sweep --executor slurm and its test (scripts/slurm-local.sh: a one-node Slurm 22.05)
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
