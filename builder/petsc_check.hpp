// PETSc/SLEPc calls inside C++: GMP_PETSC(call) turns an error code into a gmp::Error carrying
// PETSc's message and the call, so failures travel the same way as every other error (and a
// failing rank can report its θ point before the job ends). PetscHandle and StageScope own PETSc
// objects and log stages, so that a throw on any path leaks nothing and leaves no stage pushed.
#pragma once

#include <petscsys.h>

#include <cstdio>
#include <sstream>

#include "common/error.hpp"

#define GMP_PETSC(call)                                                            \
  do {                                                                             \
    const PetscErrorCode gmp_petsc_ierr_ = (call);                                 \
    if (gmp_petsc_ierr_) {                                                         \
      const char* gmp_petsc_text_ = nullptr;                                       \
      PetscErrorMessage(gmp_petsc_ierr_, &gmp_petsc_text_, nullptr);               \
      std::ostringstream gmp_petsc_os_;                                            \
      gmp_petsc_os_ << "PETSc error " << gmp_petsc_ierr_ << " ("                   \
                    << (gmp_petsc_text_ ? gmp_petsc_text_ : "?") << ") in " #call; \
      throw ::gmp::Error(gmp_petsc_os_.str());                                     \
    }                                                                              \
  } while (0)

namespace gmp {

/// Owns a PETSc object (Mat, Vec, KSP, EPS, VecScatter ...) and destroys it on scope exit, on
/// the error path too. `out()` hands the address to a PETSc creation call; a failed destroy is
/// reported on stderr (a destructor cannot throw).
template <class T, PetscErrorCode (*Destroy)(T*)>
class PetscHandle {
 public:
  PetscHandle() = default;
  ~PetscHandle() { reset(); }
  PetscHandle(const PetscHandle&) = delete;
  PetscHandle& operator=(const PetscHandle&) = delete;
  PetscHandle(PetscHandle&& o) noexcept : obj_(o.obj_) { o.obj_ = nullptr; }
  PetscHandle& operator=(PetscHandle&& o) noexcept {
    if (this != &o) {
      reset();
      obj_ = o.obj_;
      o.obj_ = nullptr;
    }
    return *this;
  }
  operator T() const { return obj_; }
  /// Destroys what is held and returns the slot for a creation call: MatCreateAIJ(..., m.out()).
  T* out() {
    reset();
    return &obj_;
  }
  void reset() {
    if (obj_ && Destroy(&obj_)) std::fprintf(stderr, "gmp: warning: a PETSc destroy call failed\n");
    obj_ = nullptr;
  }

 private:
  T obj_ = nullptr;
};

/// A PETSc log stage pushed for the lifetime of the object (popped on the error path too), and
/// the wall time spent in it added to `seconds`.
class StageScope {
 public:
  StageScope(PetscLogStage stage, double* seconds) : seconds_(seconds), start_(MPI_Wtime()) {
    GMP_PETSC(PetscLogStagePush(stage));
  }
  ~StageScope() {
    if (PetscLogStagePop()) std::fprintf(stderr, "gmp: warning: PetscLogStagePop failed\n");
    if (seconds_) *seconds_ += MPI_Wtime() - start_;
  }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;

 private:
  double* seconds_;
  double start_;
};

}  // namespace gmp
