/* gmp_status.h: the runtime's status codes, interpolation kinds and limits, shared by the public
 * C interface (gmp_runtime.h includes it) and the engines behind it, which include this header
 * alone and never the public API. */
#ifndef GMP_STATUS_H
#define GMP_STATUS_H

typedef enum {
  GMP_OK = 0,
  GMP_ERR_ARGUMENT = 1, /* a NULL pointer, a too small buffer, a NaN or Inf input */
  GMP_ERR_FILE = 2,     /* the database cannot be opened or read */
  GMP_ERR_FORMAT = 3,   /* not a GMP database, a wrong version, or inconsistent/invalid data */
  GMP_ERR_RANGE = 4,    /* θ outside the database's grid (never extrapolated) */
  GMP_ERR_SOLVER = 5,   /* the step's equations could not be solved to tolerance */
  GMP_ERR_STATE = 6     /* a call out of order, e.g. gmp_step before gmp_reset */
} gmp_status;

typedef enum {
  GMP_INTERP_LINEAR = 0, /* piecewise linear in θ, as in the paper */
  GMP_INTERP_CUBIC = 1   /* piecewise cubic Hermite with centred-difference slopes (C¹) */
} gmp_interpolation;

/* Largest number of modes (nδ) a database may have. */
#define GMP_MAX_MODES 16
/* Largest number of rigid coordinates a database may have. */
#define GMP_MAX_COORDINATES 3

#endif /* GMP_STATUS_H */
