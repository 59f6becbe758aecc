// The PETSc/SLEPc side of one θ point, on the communicator of a group of ranks.
//
// At each θ the mechanism's linearization at ρ(θ) gives K, M and a sparse null-space basis Z of
// the constraint Jacobian (builder/mechanism_point.hpp), copied into distributed AIJ matrices; the
// reduced pencil stays symmetric-definite: Kz = Zᵀ K Z, Mz = Zᵀ M Z (MatPtAP). SLEPc solves
// Kz y = λ Mz y (GHEP) by shift-and-invert around 0 with a direct factorization (MUMPS when the
// group has several ranks), and a KSP with LU solves Kz y = Zᵀ f for each static load. Results
// are gathered to every rank of the group as full-DOF vectors.
//
// Options: the eigensolver reads -eps_* and -st_* (e.g. -eps_tol, -eps_max_it); the static
// solves read -static_ksp_* and -static_pc_*.
#pragma once

#include <mpi.h>
#include <petscmat.h>

#include <vector>

#include "builder/mechanism_point.hpp"
#include "builder/petsc_check.hpp"

namespace gmp {

/// The PETSc log stages of a point's work.
struct Stages {
  int assembly = 0, eigen = 0, statics = 0;
};

/// Seconds spent per stage, accumulated over the points of a rank.
struct StageTimes {
  double assembly = 0, eigensolve = 0, static_modes = 0, selection = 0, projection = 0, write = 0;
};

/// The solves of a mechanism's point (builder/mechanism_point.hpp): the null-space basis,
/// K and M come from the model linearized at ρ(θ), and the static loads are given as vectors.
class MechanismSolver {
 public:
  explicit MechanismSolver(MPI_Comm comm);
  /// The lowest `nev` eigenpairs and the responses to the columns of `loads` (n × k). Collective.
  RawModes solve(const PointModel& p, int nev, const Eigen::MatrixXd& loads, StageTimes& times);

 private:
  MPI_Comm comm_;
  Stages stages_;
};

}  // namespace gmp
