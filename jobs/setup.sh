# Sourced by the jobs: installs the Debian 12 packages the project needs (idempotent), and
# configures and builds the project in build/ (Release). Usage: source jobs/setup.sh; gmp_setup
set -euo pipefail

GMP_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Cores of the machine (nproc would obey OMP_NUM_THREADS, set below).
GMP_CORES=$(getconf _NPROCESSORS_ONLN)
GMP_BUILD=${GMP_BUILD:-$GMP_ROOT/build}

# Open MPI refuses to run as root without these; the builder's jobs and tests run as root here.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One BLAS thread per MPI rank: threaded BLAS under mpirun oversubscribes the cores.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

GMP_PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libtoml11-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhdf5-dev libhdf5-openmpi-dev hdf5-tools
  libopenmpi-dev openmpi-bin petsc-dev slepc-dev
  python3 python3-numpy python3-matplotlib python3-dev pybind11-dev
  libzip-dev libxml2-dev libxml2-utils python3-vtk9
)

gmp_install_packages() {
  local missing=()
  for p in "${GMP_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "gmp: installing ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo=sudo
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
  fi
}

# Debian's interpreter, which has python3-matplotlib (another python3 may come first on PATH).
GMP_PYTHON=/usr/bin/python3

gmp_build() {
  cmake -S "$GMP_ROOT" -B "$GMP_BUILD" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$GMP_BUILD" -j"$GMP_CORES"
}

gmp_setup() {
  gmp_install_packages
  gmp_build
}

# The studies' helpers. gmp_field LOG REGEX: the first number in the first match of REGEX in LOG.
gmp_field() { grep -oE "$2" "$1" | head -n1 | grep -oE '[0-9.]+' | head -n1; }
# gmp_machine: this machine's cores and memory, for a study's table.
gmp_machine() { echo "$GMP_CORES cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo)"; }
