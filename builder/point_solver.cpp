#include "builder/point_solver.hpp"

#include <slepceps.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "builder/petsc_check.hpp"

namespace gmp {

namespace {

using OwnedMat = PetscHandle<Mat, MatDestroy>;
using OwnedVec = PetscHandle<Vec, VecDestroy>;
using OwnedKsp = PetscHandle<KSP, KSPDestroy>;
using OwnedEps = PetscHandle<EPS, EPSDestroy>;
using OwnedScatter = PetscHandle<VecScatter, VecScatterDestroy>;

PetscLogStage register_stage(const char* name) {
  PetscLogStage s = 0;
  GMP_PETSC(PetscLogStageRegister(name, &s));
  return s;
}

/// Distributed AIJ copy of an Eigen sparse matrix; each rank inserts its own rows, preallocated
/// exactly (the row and column layouts are PETSc's default split, so that a rectangular Z has
/// the row layout of the square matrices it multiplies).
OwnedMat to_petsc(MPI_Comm comm, const Eigen::SparseMatrix<double>& A) {
  const Eigen::SparseMatrix<double, Eigen::RowMajor> R(A);
  PetscInt rows = A.rows(), cols = A.cols();
  PetscInt lr = PETSC_DECIDE, lc = PETSC_DECIDE;
  GMP_PETSC(PetscSplitOwnership(comm, &lr, &rows));
  GMP_PETSC(PetscSplitOwnership(comm, &lc, &cols));
  PetscInt r0 = 0, c0 = 0;
  MPI_Exscan(&lr, &r0, 1, MPIU_INT, MPI_SUM, comm);
  MPI_Exscan(&lc, &c0, 1, MPIU_INT, MPI_SUM, comm);
  int rank;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) r0 = c0 = 0;  // MPI_Exscan leaves rank 0's result undefined
  std::vector<PetscInt> d(lr, 0), o(lr, 0);
  for (PetscInt r = 0; r < lr; ++r)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(R, r0 + r); it; ++it)
      ++((it.col() >= c0 && it.col() < c0 + lc) ? d[r] : o[r]);
  OwnedMat P;
  GMP_PETSC(MatCreateAIJ(comm, lr, lc, rows, cols, 0, d.data(), 0, o.data(), P.out()));
  for (PetscInt r = r0; r < r0 + lr; ++r)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(R, r); it; ++it)
      GMP_PETSC(MatSetValue(P, r, it.col(), it.value(), INSERT_VALUES));
  GMP_PETSC(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  GMP_PETSC(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  return P;
}

/// Direct factorization for a KSP: PETSc's LU on one rank, MUMPS on several.
void use_direct_solver(KSP ksp, MPI_Comm comm) {
  int size;
  MPI_Comm_size(comm, &size);
  PC pc;
  GMP_PETSC(KSPSetType(ksp, KSPPREONLY));
  GMP_PETSC(KSPGetPC(ksp, &pc));
  GMP_PETSC(PCSetType(pc, PCLU));
  if (size > 1) GMP_PETSC(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
}

/// The distributed vector on every rank.
Eigen::VectorXd gather_all(Vec v) {
  OwnedScatter sc;
  OwnedVec all;
  GMP_PETSC(VecScatterCreateToAll(v, sc.out(), all.out()));
  GMP_PETSC(VecScatterBegin(sc, v, all, INSERT_VALUES, SCATTER_FORWARD));
  GMP_PETSC(VecScatterEnd(sc, v, all, INSERT_VALUES, SCATTER_FORWARD));
  PetscInt n;
  const PetscScalar* a;
  GMP_PETSC(VecGetSize(all, &n));
  GMP_PETSC(VecGetArrayRead(all, &a));
  Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(a, n);
  GMP_PETSC(VecRestoreArrayRead(all, &a));
  return out;
}

}  // namespace

namespace {

/// The lowest `nev` eigenpairs of Zᵀ K Z y = λ Zᵀ M Z y and the static responses Zᵀ K Z y = Zᵀ f
/// for each column f of `loads`, as full-DOF vectors Z y gathered on every rank of `comm`.
RawModes solve_in_null_space(MPI_Comm comm, Mat Z, Mat K, Mat M, int nev,
                             const Eigen::MatrixXd& loads, const Stages& stages, StageTimes& times,
                             const std::string& where) {
  const int n = static_cast<int>(loads.rows());
  PetscInt row_begin, row_end;
  GMP_PETSC(MatGetOwnershipRange(Z, &row_begin, &row_end));
  RawModes raw;

  // 1. The reduced pencil.
  OwnedMat Kz, Mz;
  {
    const StageScope stage(stages.assembly, &times.assembly);
    GMP_PETSC(MatPtAP(K, Z, MAT_INITIAL_MATRIX, PETSC_DEFAULT, Kz.out()));
    GMP_PETSC(MatPtAP(M, Z, MAT_INITIAL_MATRIX, PETSC_DEFAULT, Mz.out()));
  }

  // 2. The constrained eigenproblem Kz y = λ Mz y by shift-and-invert around 0.
  OwnedVec y, phi;
  GMP_PETSC(MatCreateVecs(Z, y.out(), phi.out()));
  {
    const StageScope stage(stages.eigen, &times.eigensolve);
    OwnedEps eps;
    ST st;
    KSP ksp;
    GMP_PETSC(EPSCreate(comm, eps.out()));
    GMP_PETSC(EPSSetOperators(eps, Kz, Mz));
    GMP_PETSC(EPSSetProblemType(eps, EPS_GHEP));
    GMP_PETSC(EPSSetDimensions(eps, nev, PETSC_DEFAULT, PETSC_DEFAULT));
    GMP_PETSC(EPSSetWhichEigenpairs(eps, EPS_TARGET_MAGNITUDE));
    GMP_PETSC(EPSSetTarget(eps, 0.0));
    GMP_PETSC(EPSSetTolerances(eps, 1e-14, 500));
    GMP_PETSC(EPSGetST(eps, &st));
    GMP_PETSC(STSetType(st, STSINVERT));
    GMP_PETSC(STGetKSP(st, &ksp));
    use_direct_solver(ksp, comm);
    GMP_PETSC(EPSSetFromOptions(eps));
    GMP_PETSC(EPSSolve(eps));
    PetscInt nconv;
    GMP_PETSC(EPSGetConverged(eps, &nconv));
    if (nconv < nev) {
      EPSConvergedReason reason;
      PetscInt its;
      GMP_PETSC(EPSGetConvergedReason(eps, &reason));
      GMP_PETSC(EPSGetIterationNumber(eps, &its));
      throw Error(where + ": the eigensolver converged " + std::to_string(nconv) + " of " +
                  std::to_string(nev) + " eigenpairs in " + std::to_string(its) +
                  " iterations (reason " + EPSConvergedReasons[reason] +
                  "); raise -eps_max_it or loosen -eps_tol");
    }
    std::vector<std::pair<double, Eigen::VectorXd>> pairs;
    for (PetscInt i = 0; i < nev; ++i) {
      PetscScalar kr;
      GMP_PETSC(EPSGetEigenpair(eps, i, &kr, nullptr, y, nullptr));
      GMP_PETSC(MatMult(Z, y, phi));
      pairs.emplace_back(PetscRealPart(kr), gather_all(phi));
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    raw.lambda.resize(nev);
    raw.phi.resize(n, nev);
    for (int i = 0; i < nev; ++i) {
      raw.lambda(i) = pairs[i].first;
      raw.phi.col(i) = pairs[i].second;
    }
  }

  // 3. Static responses Kz y = Zᵀ f for each load.
  const StageScope stage(stages.statics, &times.static_modes);
  raw.statics.resize(n, loads.cols());
  if (loads.cols() > 0) {
    OwnedKsp sk;
    GMP_PETSC(KSPCreate(comm, sk.out()));
    GMP_PETSC(KSPSetOperators(sk, Kz, Kz));
    use_direct_solver(sk, comm);
    GMP_PETSC(KSPSetOptionsPrefix(sk, "static_"));
    GMP_PETSC(KSPSetFromOptions(sk));
    OwnedVec f, b;
    GMP_PETSC(VecDuplicate(phi, f.out()));
    GMP_PETSC(VecDuplicate(y, b.out()));
    for (int s = 0; s < loads.cols(); ++s) {
      GMP_PETSC(VecSet(f, 0.0));
      for (PetscInt r = row_begin; r < row_end; ++r)
        if (loads(r, s) != 0.0) GMP_PETSC(VecSetValue(f, r, loads(r, s), INSERT_VALUES));
      GMP_PETSC(VecAssemblyBegin(f));
      GMP_PETSC(VecAssemblyEnd(f));
      GMP_PETSC(MatMultTranspose(Z, f, b));
      GMP_PETSC(KSPSolve(sk, b, y));
      KSPConvergedReason reason;
      GMP_PETSC(KSPGetConvergedReason(sk, &reason));
      if (reason < 0)
        throw Error(where + ": the static mode solve failed (" + KSPConvergedReasons[reason] + ")");
      GMP_PETSC(MatMult(Z, y, phi));
      raw.statics.col(s) = gather_all(phi);
    }
  }
  return raw;
}

}  // namespace

MechanismSolver::MechanismSolver(MPI_Comm comm) : comm_(comm) {
  stages_.assembly = register_stage("GMP assembly");
  stages_.eigen = register_stage("GMP eigensolve");
  stages_.statics = register_stage("GMP static modes");
}

RawModes MechanismSolver::solve(const PointModel& p, int nev, const Eigen::MatrixXd& loads,
                                StageTimes& times) {
  const int nz = p.null_space.Z.cols();
  GMP_VERIFY(nev >= 1 && nev <= nz, p.where()
                                        << ": cannot compute " << nev
                                        << " eigenpairs of a model with " << nz << " free DOFs");
  OwnedMat Z, K, M;
  {
    const StageScope stage(stages_.assembly, &times.assembly);
    Z = to_petsc(comm_, p.null_space.Z);
    K = to_petsc(comm_, p.K);
    M = to_petsc(comm_, p.M);
  }
  return solve_in_null_space(comm_, Z, K, M, nev, loads, stages_, times, p.where());
}

}  // namespace gmp
