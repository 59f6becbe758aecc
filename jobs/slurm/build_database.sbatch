#!/usr/bin/env bash
# Slurm batch template: build a GMP database on a cluster.
#
#   sbatch --nodes=4 --ntasks-per-node=32 jobs/slurm/build_database.sbatch INPUT.toml OUT.h5 [K [gmp-build options]]
#
# e.g. K = 1 and --set reduction.grid.theta2.grid_points=65 after it. srun starts the ranks through
# the site's PMI (slurm.conf's MpiDefault); Debian's Open MPI needs PMIx: add --mpi=pmix to srun if
# the site's default is another. jobs/slurm/one_node.sh runs this template on a one-node Slurm of
# one machine and checks its database against mpirun's.
#
# P = nodes x tasks-per-node MPI ranks form P/K groups of K ranks (K = --ranks-per-point, default
# 1); each group owns a block of theta points. OUT.h5 must be on a file system every node sees
# (a parallel file system such as Lustre or GPFS, not a node's /tmp): all ranks write it together
# with MPI-IO, and the temporary file gmp-build renames at the end lives next to it.
# Choosing P and K: see docs/user-guide.md, "Running on a cluster".
#SBATCH --job-name=gmp-build
#SBATCH --time=02:00:00
#SBATCH --output=gmp-build-%j.log
set -euo pipefail
input=${1:?usage: sbatch build_database.sbatch INPUT.toml OUT.h5 [RANKS_PER_POINT]}
output=${2:?output database path on a shared file system}
ranks_per_point=${3:-1}
shift $(($# < 3 ? $# : 3))   # the rest: gmp-build's own options
: "${GMP_BIN:=$SLURM_SUBMIT_DIR/build/bin}"   # where gmp-build was installed or built

# One BLAS/OpenMP thread per rank: the ranks already fill the cores.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
# Collective buffering helps MPI-IO on parallel file systems (ROMIO hints).
export ROMIO_HINTS=${ROMIO_HINTS:-}

echo "gmp-build: $SLURM_NTASKS ranks on $SLURM_JOB_NUM_NODES nodes, $ranks_per_point per point"
srun "$GMP_BIN/gmp-build" "$input" -o "$output" --ranks-per-point "$ranks_per_point" --force "$@" -- -log_view
