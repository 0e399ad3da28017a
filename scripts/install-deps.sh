#!/usr/bin/env bash
# Installs the Debian packages that gearvib needs and this machine lacks (nothing else).
set -euo pipefail
packages=(g++ cmake make pkg-config libeigen3-dev libtomlplusplus-dev nlohmann-json3-dev
          libcli11-dev libgtest-dev libbenchmark-dev libmpfrc++-dev libmpfr-dev libgmp-dev
          # LAPACK's secular-equation solver (the sweeps' rank-one mode updates)
          liblapack-dev
          # The FE model (fem/): deal.II 9.4 (pulls PETSc, SLEPc, Trilinos, SuiteSparse/CHOLMOD),
          # the Gmsh C++ API and program, Spectra's Lanczos; CalculiX is the independent FE code
          # of the FE benchmark and checks.
          libdeal.ii-dev libgmsh-dev gmsh libspectra-dev libsuitesparse-dev calculix-ccx
          # mpirun for MPI runs of the FE programs (deal.II's MPI is OpenMPI 4.1)
          openmpi-bin
          # An optimized BLAS for CHOLMOD: the n = 2 FE benchmark runs 2x faster than with netlib.
          libopenblas0-pthread
          # The Python module (python/): pybind11, Debian's python3 with its headers, numpy for
          # the arrays and pytest for tests/python.
          pybind11-dev python3-dev python3-numpy python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The independent reference test (tests/reference) needs a python3, Debian's or another.
command -v python3 >/dev/null 2>&1 || missing+=(python3)
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
