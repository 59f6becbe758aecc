/* gmp_runtime.h: the real-time GMP reduced simulator, as a plain C interface.
 *
 * A simulator opens a database written by gmp-build, then for every time step sets the inputs at
 * the end of the step (each imposed rigid coordinate's θ, θ̇, θ̈, each free one's generalized
 * force; the amplitudes of the external loads), steps, and reads the named outputs or the reduced
 * state. The same calls serve any number of rigid coordinates, imposed or free in any mix:
 *
 *   char err[256];
 *   gmp_runtime* rt = NULL;
 *   if (gmp_open("db.h5", GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) { puts(err); ... }
 *   const int th = gmp_input_index(rt, "phi1");   // an imposed coordinate: phi1, _dot, _ddot
 *   const int tip = gmp_input_index(rt, "tip");   // a load's amplitude, by name
 *   gmp_set_input(rt, th, theta0), gmp_set_input(rt, th + 1, 0.0), gmp_set_input(rt, th + 2, 0.0);
 *   gmp_reset_inputs(rt, 0.0);                    // t0 = 0: undeformed, at rest, θ0
 *   for (k = 1; k <= steps; ++k) {                // the inputs at t_k = k h
 *     gmp_set_input(rt, th, theta), gmp_set_input(rt, th + 1, theta_dot);
 *     gmp_set_input(rt, th + 2, theta_ddot), gmp_set_input(rt, tip, force);
 *     if (gmp_step(rt) != GMP_OK) { puts(gmp_error_message(rt)); break; }
 *     gmp_get_outputs(rt, outputs, n_outputs);
 *   }
 *   gmp_close(&rt);                               // frees the instance and sets rt = NULL
 *
 * A free coordinate starts with gmp_reset_coordinates (its θ and θ̇). gmp_step_io sets every
 * input, steps and reads every output in one call: the fastest way to step. gmp_reset,
 * gmp_set_inputs and gmp_get_coordinate, which take one coordinate, are deprecated wrappers over
 * these (CHANGELOG.md), kept so that existing hosts compile and give the same numbers.
 *
 * Contracts. Every call returns a status; nothing aborts or throws. The instance allocates all
 * it needs in gmp_open (and gmp_load_dofs); gmp_set_input, gmp_step and the getters do no heap
 * allocation and no I/O, and a step costs the same every time. A failed step leaves the state as it was. An
 * instance is single-threaded: use one per thread. The step size h and ρ∞ are those of the
 * database's input ([integrator]), the same the full model uses.
 *
 * Lifetime. gmp_open makes an instance; gmp_close(&rt) frees it and sets rt to NULL, so closing
 * twice is harmless and any later call on rt returns GMP_ERR_ARGUMENT (a NULL handle). A copy of
 * the pointer taken before gmp_close dangles like any freed pointer: the library clears a marker
 * when it closes, so such a call is refused with GMP_ERR_ARGUMENT as long as the memory has not
 * been reused, and AddressSanitizer reports it, but it must not be relied on. The getters of the
 * state (gmp_get_outputs, gmp_get_state, gmp_get_dofs) return GMP_ERR_STATE before gmp_reset.
 */
#ifndef GMP_RUNTIME_H
#define GMP_RUNTIME_H

#include <stddef.h>

#include "gmp_status.h" /* gmp_status, gmp_interpolation, GMP_MAX_MODES */

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define GMP_API __attribute__((visibility("default")))
#else
#define GMP_API
#endif

typedef struct gmp_runtime gmp_runtime; /* opaque */

/* Opens and validates a database. On success *out owns a new instance (free with gmp_close).
 * On failure *out is NULL and, if error is not NULL, a message naming the file and the dataset
 * is written there (truncated to error_size, always NUL-terminated). */
GMP_API gmp_status gmp_open(const char* path, gmp_interpolation interpolation, gmp_runtime** out,
                            char* error, size_t error_size);

/* Frees *rt and sets *rt = NULL; rt == NULL or *rt == NULL (already closed) do nothing. */
GMP_API void gmp_close(gmp_runtime** rt);

/* The message of the last failed call on rt ("" if none). Owned by rt, valid until the next call.
 * For a NULL or closed handle, a static message saying so. */
GMP_API const char* gmp_error_message(const gmp_runtime* rt);

/* Sizes and constants of the database. */
GMP_API int gmp_n_modes(const gmp_runtime* rt);   /* nδ */
GMP_API int gmp_n_dofs(const gmp_runtime* rt);    /* n of the full model */
GMP_API int gmp_n_outputs(const gmp_runtime* rt); /* outputs */
/* The name of output k (0 ≤ k < gmp_n_outputs), owned by rt; "" out of range. Look an index up
 * once at set-up, then read by index. */
GMP_API const char* gmp_output_name(const gmp_runtime* rt, int k);
/* The units of output k ("m", "rad", "N m", "J", "1", ...), owned by rt; "" out of range. */
GMP_API const char* gmp_output_units(const gmp_runtime* rt, int k);
/* The rigid coordinate's name and units (e.g. "phi1" in "rad"). */
GMP_API const char* gmp_coordinate_name(const gmp_runtime* rt);
GMP_API const char* gmp_coordinate_units(const gmp_runtime* rt);
/* The database's format version: 2 (version-1 databases are refused on open, with how to rebuild). */
GMP_API int gmp_database_version(const gmp_runtime* rt);
GMP_API double gmp_step_size(const gmp_runtime* rt);
GMP_API double gmp_rho_inf(const gmp_runtime* rt);
GMP_API gmp_status gmp_theta_range(const gmp_runtime* rt, double* theta_min, double* theta_max);
/* What the modes are, for people (the database's `mode_set`: the mode counts, the prestress).
 * Owned by rt. */
GMP_API const char* gmp_mode_set(const gmp_runtime* rt);
/* The input file the database was built from (its `input` attribute). Owned by rt. */
GMP_API const char* gmp_input_text(const gmp_runtime* rt);

/* Several rigid coordinates (0.3; free ones 0.4). The number s of rigid coordinates (1 for most
 * databases), coordinate i's name ("" out of range), and the range its database covers (an
 * invariant coordinate, which turns the whole mechanism rigidly: −HUGE_VAL to HUGE_VAL). With
 * s > 1 set each coordinate's inputs with gmp_set_input (an imposed one NAME, NAME_dot, NAME_ddot;
 * a free one NAME_force and, with a servo, NAME_ref, NAME_ref_dot), start with gmp_reset_inputs
 * (all imposed) or gmp_reset_coordinates (any free), and step; gmp_reset and gmp_set_inputs,
 * which take one coordinate, return GMP_ERR_STATE. An imposed coordinate's drive torque is its θ
 * equation's residual; the energy is NaN with s > 1 unless a coordinate is free, no load acts and
 * the database has no stress stiffening. */
GMP_API int gmp_n_coordinates(const gmp_runtime* rt);
GMP_API const char* gmp_coordinate_name_at(const gmp_runtime* rt, int i);
GMP_API const char* gmp_coordinate_units_at(const gmp_runtime* rt, int i); /* "" out of range */
GMP_API gmp_status gmp_coordinate_range_at(const gmp_runtime* rt, int i, double* lo, double* hi);
/* Starts at time t0 undeformed and at rest in the modes, every imposed coordinate at the inputs
 * set so far (all of them needed), as gmp_reset does for one. */
GMP_API gmp_status gmp_reset_inputs(gmp_runtime* rt, double t0);
/* Starts at time t0 undeformed and at rest in the modes, each free coordinate i at theta[i] with
 * rate theta_dot[i] (its θ̈ from the equations), each imposed one at its inputs set so far (its
 * theta[i], theta_dot[i] not used); n ≥ gmp_n_coordinates. Any database: with one coordinate it
 * is gmp_reset for a free one and gmp_reset_inputs for an imposed one. */
GMP_API gmp_status gmp_reset_coordinates(gmp_runtime* rt, double t0, const double* theta,
                                         const double* theta_dot, size_t n);
/* Every rigid coordinate and its rate, into theta[n] and theta_dot[n] (n ≥ gmp_n_coordinates). */
GMP_API gmp_status gmp_get_coordinates(const gmp_runtime* rt, double* theta, double* theta_dot,
                                       size_t n);

/* Whether the database's rigid coordinate is imposed (1: θ, θ̇, θ̈ are inputs) or free (0: its
 * generalized force is an input; its own force elements, motor, servo or spring-damper, act in
 * the step). */
GMP_API int gmp_coordinate_imposed(const gmp_runtime* rt);

/* Inputs by name. An imposed coordinate NAME: "NAME", "NAME_dot", "NAME_ddot"; a free one: "NAME_force" (the host's
 * generalized force on θ, added to the coordinate's own force elements; held until changed, 0 at
 * first); then the amplitude of each time-varying external load by its name (the multiplier of its
 * force or moment, held until changed, 0 at first; gravity is part of the model). Look an index up
 * once at set-up (gmp_input_index: −1 for an unknown name), then set by index. An imposed
 * coordinate needs all of its inputs anew before each step. */
GMP_API int gmp_n_inputs(const gmp_runtime* rt);
GMP_API const char* gmp_input_name(const gmp_runtime* rt, int k); /* "" out of range */
GMP_API int gmp_input_index(const gmp_runtime* rt, const char* name);
GMP_API gmp_status gmp_set_input(gmp_runtime* rt, int k, double value);

/* The scenario the database was built for (database 2.7, C API 0.7): each coordinate's state at
 * t = 0, the imposed coordinates' motions and the servos' references, the loads' histories and
 * the end time, stored by gmp-build as data. gmp-sim, the FMU and Python replay it with these
 * calls; a host may too, or set its own inputs. A database before 2.7 stores none: the calls then
 * return GMP_ERR_STATE and say so. */
/* Every input's value at time t, in gmp_input_name order, into inputs[n] (n ≥ gmp_n_inputs): an
 * imposed coordinate's motion, a free one's servo reference, 0 for a free coordinate's force, the
 * loads' histories. */
GMP_API gmp_status gmp_scenario_inputs(const gmp_runtime* rt, double t, double* inputs, size_t n);
/* Each coordinate's θ and θ̇ at t = 0 (the geometry's), into theta[n], theta_dot[n]. */
GMP_API gmp_status gmp_scenario_start(const gmp_runtime* rt, double* theta, double* theta_dot,
                                      size_t n);
/* Its end time t_end [s]. */
GMP_API gmp_status gmp_scenario_end_time(const gmp_runtime* rt, double* t_end);
/* Changes it by n assignments "KEY=VALUE", all or nothing. KEY is integrator.step,
 * integrator.rho_inf, integrator.t_end, coordinates.NAME.motion.FIELD (a coordinate with a motion)
 * or loads[K].history.FIELD (also loads.NAME.history.FIELD), FIELD one of kind, initial,
 * amplitude, frequency, speed, duration, as in the input file. A changed kind keeps the parameters
 * it shares with the old kind and needs the others among the assignments. integrator.step and
 * integrator.rho_inf also set that value on the integrator (gmp_set_integrator), the other kept
 * as the runtime has it. On any error nothing changes:
 * GMP_ERR_ARGUMENT, and the message names the assignment and what is wrong. */
GMP_API gmp_status gmp_scenario_set(gmp_runtime* rt, const char* const* assignments, size_t n);

/* Deprecated (a wrapper: gmp_set_input on the coordinate's three inputs and gmp_reset_inputs for
 * an imposed coordinate, gmp_reset_coordinates for a free one). A database of one coordinate:
 * starts at time t0 undeformed and at rest (δ = δ̇ = 0), with the inputs at t0 giving the initial
 * accelerations. A free coordinate starts at θ with rate θ̇; its θ̈ comes from the equations
 * (theta_ddot is not used). The load amplitudes are those set (0 until set). GMP_ERR_STATE for a
 * database of several coordinates. */
GMP_API gmp_status gmp_reset(gmp_runtime* rt, double t0, double theta, double theta_dot,
                             double theta_ddot);

/* Deprecated (a wrapper: gmp_set_input on the coordinate's first three inputs). A database of one
 * imposed coordinate: its inputs at the end of the next step, t_{n+1} = t_n + h: θ and its first
 * two time derivatives. GMP_ERR_STATE for a free coordinate (use gmp_set_input) or several. */
GMP_API gmp_status gmp_set_inputs(gmp_runtime* rt, double theta, double theta_dot,
                                  double theta_ddot);

/* Checks that the simulator's step is the database's h (the full model's, which the reduced one
 * must share to be compared with it): GMP_OK if |h − gmp_step_size| ≤ 1e-12 h, else
 * GMP_ERR_ARGUMENT; the state is not touched either way. */
GMP_API gmp_status gmp_check_step_size(gmp_runtime* rt, double h);

/* Advances the reduced model by one step of size h with the inputs last set. */
GMP_API gmp_status gmp_step(gmp_runtime* rt);

/* The fused call of a real-time loop: sets every input (n_in = gmp_n_inputs values, in the order of
 * gmp_input_name), steps, and writes every output (n_out ≥ gmp_n_outputs), with one lookup of θ in
 * the grid. On failure nothing changes: the state, the inputs and outputs[] are as they were. */
GMP_API gmp_status gmp_step_io(gmp_runtime* rt, const double* inputs, size_t n_in, double* outputs,
                               size_t n_out);

/* The integrator: the step size h [s] and ρ∞ ∈ [0, 1] from now on (defaults: the database's,
 * gmp_step_size and gmp_rho_inf). Nothing in the database depends on h: a rig runs at its own
 * rate. Drops the state: call gmp_reset next. */
GMP_API gmp_status gmp_set_integrator(gmp_runtime* rt, double h, double rho_inf);

/* n > 0: every step does exactly n Newton corrections and does not check the residual (a bounded
 * cost per step; 1 is exact for an imposed coordinate, whose reduced equations are linear, and 2
 * sufficed for the slider-crank's free one); n = 0: iterate to the tolerance (the default). */
GMP_API gmp_status gmp_set_fixed_iterations(gmp_runtime* rt, int n);

/* A host force that depends on the state (a controller in the host: 0.4). The step then takes free
 * coordinate i's NAME_force F as F − stiffness (θ − θ_n) − damping (θ̇ − θ̇_n), about the state
 * (θ_n, θ̇_n) at the step's start from which the host computed F: for a PD servo in the host, its
 * gains. Without it the host's torque is explicit, which diverges when h damping exceeds twice the
 * joint's condensed inertia (on the two-link arm 4e-5 kg m² against Kd = 3 N m s at h = 1e-4 s:
 * docs/validation.md "Several free coordinates"). Both ≥ 0; 0 and 0 (the default) take F as it is. */
GMP_API gmp_status gmp_set_force_gradient(gmp_runtime* rt, int coordinate, double stiffness,
                                          double damping);

/* on ≠ 0 (the default): the step runs on fixed-size kernels where they apply (one coordinate:
 * nδ ≤ 4 and linear interpolation, over one packed table per grid point; several: nδ ≤ 8, 2 of them); on = 0:
 * always the general path (dynamic sizes), the reference the kernels are tested against. The same
 * equations, equal to round-off; the state is kept. A set-up call: it may allocate. */
GMP_API gmp_status gmp_use_fixed_size_kernels(gmp_runtime* rt, int on);

/* The Newton iterations the last step took (0 before the first step). */
GMP_API int gmp_last_iterations(const gmp_runtime* rt);

/* Time of the current state (NaN before gmp_reset). */
GMP_API double gmp_time(const gmp_runtime* rt);

/* The outputs of the current state, in the order of gmp_output_name; n must be ≥ gmp_n_outputs. */
GMP_API gmp_status gmp_get_outputs(const gmp_runtime* rt, double* outputs, size_t n);

/* Deprecated (a wrapper over gmp_get_coordinates): the first rigid coordinate θ and its rate θ̇
 * of the current state (imposed: the last inputs). */
GMP_API gmp_status gmp_get_coordinate(const gmp_runtime* rt, double* theta, double* theta_dot);

/* The reduced state δ, δ̇ of the current state; each array must hold ≥ gmp_n_modes values. */
GMP_API gmp_status gmp_get_state(const gmp_runtime* rt, double* delta, double* delta_dot, size_t n);

/* Reads the modes Ψ(θ) of every grid point (/modes/psi) for gmp_get_dofs (0.5). gmp_open leaves
 * them in the file: they are n nδ values per point, gigabytes for a large model on a fine grid,
 * and a simulator that reads only the outputs never needs them. A set-up call, like gmp_open (I/O
 * and allocation); the state is kept; a second call does nothing. GMP_ERR_FORMAT if the database
 * has none (gmp-build --no-psi), GMP_ERR_FILE if it cannot be read or is no longer the file that
 * gmp_open read (rebuilt or replaced since: open it again). */
GMP_API gmp_status gmp_load_dofs(gmp_runtime* rt);

/* The full DOF vector q = Ψ(θ) δ of the current state (back-transformation of all DOFs);
 * n must be ≥ gmp_n_dofs. Costs O(n nδ). GMP_ERR_STATE before gmp_load_dofs. */
GMP_API gmp_status gmp_get_dofs(const gmp_runtime* rt, double* q, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* GMP_RUNTIME_H */
