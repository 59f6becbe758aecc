// PETSc/SLEPc calls inside C++: GMP_PETSC(call) turns an error code into a gmp::Error carrying
// PETSc's message and the call, so failures travel the same way as every other error (and a
// failing rank can report its θ point before the job ends).
#pragma once

#include <petscsys.h>

#include <sstream>

#include "common/error.hpp"

#define GMP_PETSC(call)                                                                 \
  do {                                                                                  \
    const PetscErrorCode gmp_petsc_ierr_ = (call);                                      \
    if (gmp_petsc_ierr_) {                                                              \
      const char* gmp_petsc_text_ = nullptr;                                            \
      PetscErrorMessage(gmp_petsc_ierr_, &gmp_petsc_text_, nullptr);                    \
      std::ostringstream gmp_petsc_os_;                                                 \
      gmp_petsc_os_ << "PETSc error " << gmp_petsc_ierr_ << " ("                        \
                    << (gmp_petsc_text_ ? gmp_petsc_text_ : "?") << ") in " #call;      \
      throw ::gmp::Error(gmp_petsc_os_.str());                                          \
    }                                                                                   \
  } while (0)
