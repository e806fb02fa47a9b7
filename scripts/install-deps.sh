#!/usr/bin/env bash
# Installs the Debian 12 packages that ripples needs to build, test and plot; with the argument
# "bench", also LAMMPS for the side-by-side benchmark. clang-14, its sanitizer and libFuzzer
# runtimes (libclang-rt-14-dev), LLVM's OpenMP with Archer (libomp-14-dev) and llvm-symbolizer
# (llvm-14) are for the sanitizer and fuzzing jobs of `make test` (docs/reliability.md). python3-dev and
# pybind11-dev build the Python module; python3-pytest runs its tests; python3-tqdm (progress bars) and
# python3-xarray (Datasets of results) are the optional parts of it that the tests check too (docs/python.md).
# Idempotent: packages already present are not touched, and apt-get runs only if one is missing.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libtomlplusplus-dev libcli11-dev libfmt-dev libhdf5-dev hdf5-tools libssl-dev libfftw3-dev
  libopenmpi-dev openmpi-bin libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py
  python3-dev pybind11-dev python3-pytest python3-tqdm python3-xarray
  clang-14 libclang-rt-14-dev libomp-14-dev llvm-14
)
if [ "${1:-}" = bench ]; then packages+=(lammps); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
