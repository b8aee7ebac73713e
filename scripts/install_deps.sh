#!/usr/bin/env bash
# Install the Debian 12 packages ContactMG needs (only those missing).
set -euo pipefail
PACKAGES=(build-essential cmake ninja-build pkg-config
  libeigen3-dev libsuitesparse-dev libopenblas-dev libcgal-dev libhdf5-dev
  gmsh libgmsh-dev libtoml11-dev libcli11-dev libmuparser-dev libfmt-dev
  libgtest-dev libmetis-dev python3-matplotlib clang-format
  strace             # the kill test of the output set (CTest output_kill)
  clang-14 libclang-rt-14-dev  # the libFuzzer harnesses (scripts/run_fuzz.sh)
  libpetsc-real-dev   # optional: contactmg-petsc (petsc-rsls/ssls of compare), contactmg-mpi, contactmg::parallel
  libhdf5-openmpi-dev # contactmg-mpi's solution file (parallel HDF5, the one PETSc links)
  openmpi-bin)        # mpiexec for contactmg-mpi and its tests
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
