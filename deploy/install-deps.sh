#!/usr/bin/env bash
# Installs every Debian package SRMT fleet needs to build, test and run. Idempotent: packages
# already present are skipped, and apt is not touched at all when nothing is missing.
# Usage: deploy/install-deps.sh [--with-reference]   (reference: python3-torch and OpenBLAS for
# the PyTorch reference tests and benchmarks, Chromium with its WebDriver for the dashboard's
# browser test, Slurm and munge for the Slurm cluster test: what tests/run.sh needs beyond
# training; also SRMT_WITH_REFERENCE=1)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev fastddsgen fastdds-tools
  libeigen3-dev
  libsuitesparse-dev libgraphblas-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libzstd-dev
  libcpp-httplib-dev libboost-dev
  libopenmpi-dev openmpi-bin
  libssl-dev openssl
  python3 python3-numpy python3-dev pybind11-dev python3-pytest
  iproute2 nftables
)
if [[ "${1:-}" == "--with-reference" || "${SRMT_WITH_REFERENCE:-0}" == "1" ]]; then
  # python3-torch for the PyTorch reference tests; OpenBLAS so that the model bench compares
  # against torch on an optimised BLAS (Debian's torch otherwise runs the reference BLAS).
  packages+=(python3-torch libopenblas0-pthread)
  # Debian's Chromium and chromedriver: tests/monitor's browser test opens srmt_monitor --http.
  packages+=(chromium chromium-driver fonts-liberation)
  # Slurm and munge: tests/multihost's Slurm cluster of namespace nodes runs the sbatch script.
  packages+=(slurmctld slurmd slurm-client munge)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
