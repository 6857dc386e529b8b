#!/usr/bin/env bash
# Installs every Debian package impulse needs to build, test and train.
# Idempotent: re-running it installs nothing new. Run as root on Debian 12.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libsuitesparse-dev libtbb-dev libxsmm-dev libdnnl-dev
  ocl-icd-opencl-dev  # libdnnl-dev's CMake config requires OpenCL, only a Recommends of it
  libhdf5-dev hdf5-tools libassimp-dev libopenvdb-dev coinor-libipopt-dev
  libgmsh-dev gmsh python3-gmsh
  nlohmann-json3-dev libcli11-dev
  nettle-dev  # SHA-256 of the shipped weights (io/shipped_checksums.cpp)
  libaec-dev zlib1g-dev  # what the static HDF5 in the programs links (cmake/Dependencies.cmake)
  libboost-dev  # Boost.Graph's reverse Cuthill-McKee order, header-only (neural/vertex_order.hpp)
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-torch python3-h5py python3-numpy
  python3-matplotlib python3-pytest
  libopenblas0-pthread libtcmalloc-minimal4
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
