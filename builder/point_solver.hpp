// The PETSc/SLEPc side of one θ point, on the communicator of a group of ranks.
//
// M and K are assembled once as distributed AIJ matrices. At each θ the slider constraint
// B(θ) q = 0 is eliminated with a sparse null-space basis Z(θ) (q = Z y: two DOFs of the element
// holding θ are expressed through the other two), which keeps the pencil symmetric-definite:
// Kz = Zᵀ K Z, Mz = Zᵀ M Z (MatPtAP). SLEPc solves Kz y = λ Mz y (GHEP) by shift-and-invert
// around 0 with a direct factorization (MUMPS when the group has several ranks), and a KSP with
// LU solves Kz y = Zᵀ f for each static constraint mode. Results are gathered to every rank of
// the group as full-DOF vectors.
//
// MechanismSolver does the same for a mechanism, whose Z, K and M change with θ.
//
// Options: the eigensolver reads -eps_* and -st_* (e.g. -eps_tol, -eps_max_it); the static
// solves read -static_ksp_* and -static_pc_*.
#pragma once

#include <mpi.h>
#include <petscmat.h>

#include <vector>

#include "builder/mechanism_point.hpp"
#include "builder/mode_set.hpp"
#include "builder/petsc_check.hpp"
#include "common/beam_model.hpp"

namespace gmp {

/// The PETSc log stages of a point's work.
struct Stages {
  int assembly = 0, eigen = 0, statics = 0;
};

/// Seconds spent per stage, accumulated over the points of a rank.
struct StageTimes {
  double assembly = 0, eigensolve = 0, static_modes = 0, selection = 0, projection = 0, write = 0;
};

class PointSolver {
 public:
  /// Does not take ownership of the beam. Collective on comm.
  PointSolver(MPI_Comm comm, const HermiteBeam& beam, std::vector<int> static_dofs);
  ~PointSolver();
  PointSolver(const PointSolver&) = delete;
  PointSolver& operator=(const PointSolver&) = delete;

  /// The lowest `nev` constrained eigenpairs and the static responses at θ. Collective.
  /// @throws gmp::Error naming θ if the eigensolver does not converge or a solve fails.
  RawModes solve(double theta, int nev, StageTimes& times);

 private:
  MPI_Comm comm_;
  const HermiteBeam& beam_;
  std::vector<int> static_dofs_;
  PetscHandle<Mat, MatDestroy> M_, K_;
  PetscInt row_begin_ = 0, row_end_ = 0;
  int stage_assembly_ = 0, stage_eigen_ = 0, stage_static_ = 0;

  PetscHandle<Mat, MatDestroy> null_space_basis(double theta) const;
};

/// The same solves for a mechanism's point (builder/mechanism_point.hpp): the null-space basis,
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
