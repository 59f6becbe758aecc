// The binary of gmp's FMI 3.0 co-simulation FMU: binaries/x86_64-linux/NAME.so in the archive that
// gmp-fmu writes. It runs the reduced model through the runtime's C API on the database in the FMU's
// resources/database.h5, with the variables of fmu/fmu_layout.hpp.
//
// Calling sequence (FMI 3.0, section 4.2): fmi3InstantiateCoSimulation → (set parameters and
// inputs) → fmi3EnterInitializationMode(startTime) → (set inputs, get outputs) →
// fmi3ExitInitializationMode → { set inputs, fmi3DoStep(t, H), get outputs } → fmi3Terminate →
// fmi3FreeInstance (fmi3Reset returns to the instantiated state). Any call out of this order, an
// unknown value reference, a communication step that is not a whole multiple of integrator.h (or,
// for an imposed coordinate, not h itself: its inputs are the motion at the step's end), a
// communication point other than the FMU's time, or a step the runtime refuses (θ outside the
// grid, a solver failure) returns fmi3Error and logs a message through the importer's callback
// (category logStatusError); nothing throws or aborts. Instances are independent (one runtime
// each, no global state), so several may run at once, each on one thread at a time.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "fmu/fmi3.h"
#include "fmu/fmu_layout.hpp"
#include "gmp_runtime.h"

namespace {

using gmp::fmu::Variable;
using C = Variable::Causality;
using R = Variable::Role;

struct Instance {
  static constexpr unsigned long kAlive = 0x676d70464d55494eUL;  // "GMPFMUIN"
  enum class Mode { instantiated, initialization, step, terminated, failed };
  unsigned long magic = kAlive;
  std::string name;
  fmi3InstanceEnvironment environment = nullptr;
  fmi3LogMessageCallback log = nullptr;
  gmp_runtime* rt = nullptr;
  gmp::fmu::Layout layout;
  std::vector<double> value;                 ///< parameters' and inputs' values, by value reference
  std::vector<fmi3ValueReference> input_vr;  ///< the value reference of the runtime's input k
  std::vector<double> outputs;               ///< the runtime's outputs of the current state
  Mode mode = Mode::instantiated;
  double t0 = 0.0;
  long steps = 0;  ///< internal steps since t0: the time is t0 + steps h, without accumulation
  double h = 0.0;  ///< the step of the run in progress (integrator.h at fmi3ExitInitializationMode)

  ~Instance() {
    magic = 0;
    gmp_close(&rt);
  }
  double time() const { return t0 + static_cast<double>(steps) * h; }
  double param(R role) const {
    for (size_t vr = 0; vr < layout.variables.size(); ++vr)
      if (layout.variables[vr].role == role) return value[vr];
    return 0.0;
  }
};

Instance* alive(fmi3Instance p) {
  auto* in = static_cast<Instance*>(p);
  return in && in->magic == Instance::kAlive ? in : nullptr;
}

void log_message(fmi3LogMessageCallback log, fmi3InstanceEnvironment env, fmi3Status status,
                 const std::string& text) {
  if (log) log(env, status, "logStatusError", text.c_str());
}

fmi3Status fail(Instance* in, const std::string& text) {
  log_message(in->log, in->environment, fmi3Error, in->name + ": " + text);
  return fmi3Error;
}

const char* mode_name(Instance::Mode m) {
  switch (m) {
    case Instance::Mode::instantiated:
      return "Instantiated";
    case Instance::Mode::initialization:
      return "Initialization Mode";
    case Instance::Mode::step:
      return "Step Mode";
    case Instance::Mode::terminated:
      return "Terminated";
    case Instance::Mode::failed:
      return "the error state (call fmi3Reset or fmi3FreeInstance)";
  }
  return "?";
}

fmi3Status wrong_mode(Instance* in, const char* call) {
  return fail(in, std::string(call) + ": not allowed in " + mode_name(in->mode));
}

/// Starts the runtime at t0 with the current parameters and inputs (imposed: the inputs are the
/// motion at t0; free: start.* are θ and θ̇ at t0, the inputs the force and the servo's reference).
fmi3Status start_run(Instance* in) {
  gmp_runtime* rt = in->rt;
  const double h = in->param(R::step), rho = in->param(R::rho_inf);
  if (gmp_set_integrator(rt, h, rho) != GMP_OK) return fail(in, gmp_error_message(rt));
  for (size_t k = 0; k < in->input_vr.size(); ++k) {
    const double v = in->value[in->input_vr[k]];
    // Every input before the reset: an imposed coordinate's motion at t0, a free one's force and
    // reference, and the loads' amplitudes, which the initial accelerations use.
    if (gmp_set_input(rt, static_cast<int>(k), v) != GMP_OK) return fail(in, gmp_error_message(rt));
  }
  // Each free coordinate at its start.* parameters; the imposed ones at their inputs.
  double theta0[GMP_MAX_COORDINATES] = {}, theta_dot0[GMP_MAX_COORDINATES] = {};
  for (size_t vr = 0; vr < in->layout.variables.size(); ++vr) {
    const Variable& v = in->layout.variables[vr];
    if (v.role == R::start_theta) theta0[v.coordinate] = in->value[vr];
    if (v.role == R::start_theta_dot) theta_dot0[v.coordinate] = in->value[vr];
  }
  const gmp_status s =
      gmp_reset_coordinates(rt, in->t0, theta0, theta_dot0, in->layout.coordinates.size());
  if (s != GMP_OK) return fail(in, gmp_error_message(rt));
  in->h = h;
  in->steps = 0;
  gmp_get_outputs(rt, in->outputs.data(), in->outputs.size());
  return fmi3OK;
}

/// Every entry point: a live instance, and no exception across the C boundary.
template <class F>
fmi3Status guarded(fmi3Instance instance, const char* call, F&& f) {
  Instance* in = alive(instance);
  if (!in) return fmi3Error;  // no instance to log through
  try {
    return f(in);
  } catch (const std::exception& e) {
    return fail(in, std::string(call) + ": " + e.what());
  } catch (...) {
    return fail(in, std::string(call) + ": unknown exception");
  }
}

fmi3Status unsupported(fmi3Instance instance, const char* call) {
  return guarded(instance, call, [&](Instance* in) {
    return fail(in, std::string(call) +
                        ": not supported (a co-simulation FMU without event mode, clocks, FMU "
                        "state, directional derivatives or variables other than Float64)");
  });
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return "3.0"; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean, size_t, const fmi3String[]) {
  // Errors are always logged (logStatusError is the only category); nothing else is.
  return guarded(instance, "fmi3SetDebugLogging", [](Instance*) { return fmi3OK; });
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean, fmi3Boolean,
                                         fmi3Boolean eventModeUsed, fmi3Boolean,
                                         const fmi3ValueReference[], size_t,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback) {
  const std::string name = instanceName ? instanceName : "(unnamed)";
  auto refuse = [&](const std::string& text) -> fmi3Instance {
    log_message(logMessage, instanceEnvironment, fmi3Error,
                name + ": fmi3InstantiateCoSimulation: " + text);
    return nullptr;
  };
  try {
    if (!instanceName || !*instanceName) return refuse("instanceName must be a non-empty string");
    if (!resourcePath)
      return refuse("resourcePath is NULL (the database is in the FMU's resources/)");
    if (eventModeUsed)
      return refuse("eventModeUsed: this FMU has no event mode (hasEventMode is false)");
    std::string db = resourcePath;
    if (!db.empty() && db.back() != '/') db += '/';
    db += "database.h5";
    const std::string token = gmp::fmu::instantiation_token(db);
    if (!instantiationToken || token != instantiationToken)
      return refuse(std::string("instantiationToken ") +
                    (instantiationToken ? instantiationToken : "NULL") +
                    " does not match the FMU's database " + db + " (" + token + ")");
    auto in = std::make_unique<Instance>();
    in->name = name, in->environment = instanceEnvironment, in->log = logMessage;
    char err[1024];
    if (gmp_open(db.c_str(), GMP_INTERP_LINEAR, &in->rt, err, sizeof err) != GMP_OK)
      return refuse(err);
    in->layout = gmp::fmu::layout(in->rt, db);
    const auto& vars = in->layout.variables;
    in->value.assign(vars.size(), 0.0);
    in->input_vr.assign(gmp_n_inputs(in->rt), 0);
    for (size_t vr = 0; vr < vars.size(); ++vr) {
      in->value[vr] = vars[vr].start;
      if (vars[vr].role == R::input)
        in->input_vr[vars[vr].index] = static_cast<fmi3ValueReference>(vr);
    }
    in->outputs.assign(in->layout.n_outputs, 0.0);
    return in.release();
  } catch (const std::exception& e) {
    return refuse(e.what());
  } catch (...) {
    return refuse("unknown exception");
  }
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String, fmi3String,
                                          fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback log) {
  log_message(log, env, fmi3Error,
              std::string(instanceName ? instanceName : "") +
                  ": fmi3InstantiateModelExchange: this FMU is for co-simulation only");
  return nullptr;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String, fmi3String,
                                               fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback,
                                               fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  log_message(log, env, fmi3Error,
              std::string(instanceName ? instanceName : "") +
                  ": fmi3InstantiateScheduledExecution: this FMU is for co-simulation only");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance instance) { delete alive(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean, fmi3Float64,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined,
                                       fmi3Float64 stopTime) {
  return guarded(instance, "fmi3EnterInitializationMode", [&](Instance* in) {
    if (in->mode != Instance::Mode::instantiated)
      return wrong_mode(in, "fmi3EnterInitializationMode");
    if (!std::isfinite(startTime))
      return fail(in, "fmi3EnterInitializationMode: startTime is not finite");
    if (stopTimeDefined && !(stopTime >= startTime))
      return fail(in, "fmi3EnterInitializationMode: stopTime is before startTime");
    in->t0 = startTime, in->steps = 0;
    in->mode = Instance::Mode::initialization;
    return fmi3OK;
  });
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  return guarded(instance, "fmi3ExitInitializationMode", [](Instance* in) {
    if (in->mode != Instance::Mode::initialization)
      return wrong_mode(in, "fmi3ExitInitializationMode");
    const fmi3Status s = start_run(in);
    in->mode = s == fmi3OK ? Instance::Mode::step : Instance::Mode::failed;
    return s;
  });
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
  return guarded(instance, "fmi3Terminate", [](Instance* in) {
    if (in->mode != Instance::Mode::step && in->mode != Instance::Mode::initialization)
      return wrong_mode(in, "fmi3Terminate");
    in->mode = Instance::Mode::terminated;
    return fmi3OK;
  });
}

fmi3Status fmi3Reset(fmi3Instance instance) {
  return guarded(instance, "fmi3Reset", [](Instance* in) {
    for (size_t vr = 0; vr < in->value.size(); ++vr) in->value[vr] = in->layout.variables[vr].start;
    in->t0 = 0.0, in->steps = 0;
    in->mode = Instance::Mode::instantiated;
    return fmi3OK;
  });
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vrs[], size_t n,
                          fmi3Float64 values[], size_t nValues) {
  return guarded(instance, "fmi3GetFloat64", [&](Instance* in) {
    if (n == 0) return fmi3OK;
    if (!vrs || !values || nValues != n)
      return fail(in,
                  "fmi3GetFloat64: NULL arrays, or nValues other than nValueReferences (all "
                  "variables are scalars)");
    const bool have_state =
        in->mode == Instance::Mode::step || in->mode == Instance::Mode::terminated;
    if (in->mode == Instance::Mode::initialization) {
      // The outputs at the start time follow the parameters and inputs set so far.
      for (size_t i = 0; i < n; ++i)
        if (vrs[i] < in->value.size() && in->layout.variables[vrs[i]].causality == C::output) {
          if (start_run(in) != fmi3OK) return fmi3Error;
          break;
        }
    }
    for (size_t i = 0; i < n; ++i) {
      if (vrs[i] >= in->value.size())
        return fail(in, "fmi3GetFloat64: unknown value reference " + std::to_string(vrs[i]));
      const Variable& v = in->layout.variables[vrs[i]];
      if (v.causality == C::output && !(have_state || in->mode == Instance::Mode::initialization))
        return fail(in, "fmi3GetFloat64: " + v.name + " has no value in " + mode_name(in->mode));
      double theta[GMP_MAX_COORDINATES] = {}, theta_dot[GMP_MAX_COORDINATES] = {};
      switch (v.role) {
        case R::time:
          values[i] = in->mode == Instance::Mode::instantiated ? in->t0 : in->time();
          break;
        case R::output:
          values[i] = in->outputs[v.index];
          break;
        case R::coordinate:
        case R::coordinate_rate:
          gmp_get_coordinates(in->rt, theta, theta_dot, GMP_MAX_COORDINATES);
          values[i] = v.role == R::coordinate ? theta[v.coordinate] : theta_dot[v.coordinate];
          break;
        default:
          values[i] = in->value[vrs[i]];
      }
    }
    return fmi3OK;
  });
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vrs[], size_t n,
                          const fmi3Float64 values[], size_t nValues) {
  return guarded(instance, "fmi3SetFloat64", [&](Instance* in) {
    if (n == 0) return fmi3OK;
    if (!vrs || !values || nValues != n)
      return fail(in,
                  "fmi3SetFloat64: NULL arrays, or nValues other than nValueReferences (all "
                  "variables are scalars)");
    // Check every value before changing any.
    for (size_t i = 0; i < n; ++i) {
      if (vrs[i] >= in->value.size())
        return fail(in, "fmi3SetFloat64: unknown value reference " + std::to_string(vrs[i]));
      const Variable& v = in->layout.variables[vrs[i]];
      const double x = values[i];
      if (v.causality == C::independent || v.causality == C::output)
        return fail(in, "fmi3SetFloat64: " + v.name + " is an " +
                            (v.causality == C::output ? "output" : "independent variable") +
                            " and cannot be set");
      if (v.causality == C::parameter && in->mode != Instance::Mode::instantiated &&
          in->mode != Instance::Mode::initialization)
        return fail(in, "fmi3SetFloat64: " + v.name +
                            " is a fixed parameter: set it before fmi3ExitInitializationMode");
      if (v.causality == C::input && in->mode != Instance::Mode::instantiated &&
          in->mode != Instance::Mode::initialization && in->mode != Instance::Mode::step)
        return wrong_mode(in, "fmi3SetFloat64");
      if (!std::isfinite(x))
        return fail(in, "fmi3SetFloat64: " + v.name + " = " + std::to_string(x) + " is not finite");
      if (v.role == R::step && !(x > 0.0))
        return fail(in, "fmi3SetFloat64: integrator.h = " + std::to_string(x) + " s must be > 0");
      if (v.role == R::rho_inf && !(x >= 0.0 && x <= 1.0))
        return fail(
            in, "fmi3SetFloat64: integrator.rho_inf = " + std::to_string(x) + " must be in [0, 1]");
    }
    for (size_t i = 0; i < n; ++i) in->value[vrs[i]] = values[i];
    return fmi3OK;
  });
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 H, fmi3Boolean,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  return guarded(instance, "fmi3DoStep", [&](Instance* in) {
    if (in->mode != Instance::Mode::step) return wrong_mode(in, "fmi3DoStep");
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (terminateSimulation) *terminateSimulation = false;
    if (earlyReturn) *earlyReturn = false;
    if (lastSuccessfulTime) *lastSuccessfulTime = in->time();
    const double h = in->h;
    char m[320];
    if (!(std::abs(t - in->time()) <= 1e-6 * h)) {
      std::snprintf(
          m, sizeof m,
          "fmi3DoStep: currentCommunicationPoint = %.17g s, but the FMU is at t = %.17g s", t,
          in->time());
      return fail(in, m);
    }
    const double k_real = H / h;
    const long k = std::isfinite(k_real) ? std::lround(k_real) : 0;
    if (k < 1 || std::abs(H - static_cast<double>(k) * h) > 1e-9 * H) {
      std::snprintf(m, sizeof m,
                    "fmi3DoStep: communicationStepSize = %.17g s is not a whole multiple of "
                    "integrator.h = %.17g s",
                    H, h);
      return fail(in, m);
    }
    if (in->layout.imposed && k != 1) {
      std::snprintf(
          m, sizeof m,
          "fmi3DoStep: communicationStepSize = %.17g s: the imposed coordinate's inputs are its "
          "motion at the end of the step, so each communication step must be integrator.h = "
          "%.17g s",
          H, h);
      return fail(in, m);
    }
    for (long j = 0; j < k; ++j) {
      for (size_t i = 0; i < in->input_vr.size(); ++i)
        if (gmp_set_input(in->rt, static_cast<int>(i), in->value[in->input_vr[i]]) != GMP_OK) {
          in->mode = Instance::Mode::failed;
          return fail(in, std::string("fmi3DoStep: ") + gmp_error_message(in->rt));
        }
      if (gmp_step(in->rt) != GMP_OK) {
        in->mode = Instance::Mode::failed;
        std::snprintf(m, sizeof m, "fmi3DoStep at t = %.17g s: ", in->time());
        return fail(in, m + std::string(gmp_error_message(in->rt)));
      }
      ++in->steps;
      if (lastSuccessfulTime) *lastSuccessfulTime = in->time();
    }
    gmp_get_outputs(in->rt, in->outputs.data(), in->outputs.size());
    return fmi3OK;
  });
}

// Accessors of the types the FMU has no variable of: nothing to get or set.
#define GMP_FMI3_NO_VARIABLES(T)                                                                \
  fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference[], size_t n, fmi3##T[], \
                        size_t) {                                                               \
    return n == 0 ? guarded(instance, "fmi3Get" #T, [](Instance*) { return fmi3OK; })           \
                  : unsupported(instance, "fmi3Get" #T);                                        \
  }                                                                                             \
  fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference[], size_t n,            \
                        const fmi3##T[], size_t) {                                              \
    return n == 0 ? guarded(instance, "fmi3Set" #T, [](Instance*) { return fmi3OK; })           \
                  : unsupported(instance, "fmi3Set" #T);                                        \
  }
GMP_FMI3_NO_VARIABLES(Float32)
GMP_FMI3_NO_VARIABLES(Int8)
GMP_FMI3_NO_VARIABLES(UInt8)
GMP_FMI3_NO_VARIABLES(Int16)
GMP_FMI3_NO_VARIABLES(UInt16)
GMP_FMI3_NO_VARIABLES(Int32)
GMP_FMI3_NO_VARIABLES(UInt32)
GMP_FMI3_NO_VARIABLES(Int64)
GMP_FMI3_NO_VARIABLES(UInt64)
GMP_FMI3_NO_VARIABLES(Boolean)
GMP_FMI3_NO_VARIABLES(String)
#undef GMP_FMI3_NO_VARIABLES

// The entry points of capabilities that modelDescription.xml does not declare.
#define GMP_FMI3_UNSUPPORTED(name, ...) \
  fmi3Status name(fmi3Instance instance, __VA_ARGS__) { return unsupported(instance, #name); }
GMP_FMI3_UNSUPPORTED(fmi3GetBinary, const fmi3ValueReference[], size_t, size_t[], fmi3Binary[],
                     size_t)
GMP_FMI3_UNSUPPORTED(fmi3SetBinary, const fmi3ValueReference[], size_t, const size_t[],
                     const fmi3Binary[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetClock, const fmi3ValueReference[], size_t, fmi3Clock[])
GMP_FMI3_UNSUPPORTED(fmi3SetClock, const fmi3ValueReference[], size_t, const fmi3Clock[])
GMP_FMI3_UNSUPPORTED(fmi3GetNumberOfVariableDependencies, fmi3ValueReference, size_t*)
GMP_FMI3_UNSUPPORTED(fmi3GetVariableDependencies, fmi3ValueReference, size_t[],
                     fmi3ValueReference[], size_t[], fmi3DependencyKind[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetFMUState, fmi3FMUState*)
GMP_FMI3_UNSUPPORTED(fmi3SetFMUState, fmi3FMUState)
GMP_FMI3_UNSUPPORTED(fmi3FreeFMUState, fmi3FMUState*)
GMP_FMI3_UNSUPPORTED(fmi3SerializedFMUStateSize, fmi3FMUState, size_t*)
GMP_FMI3_UNSUPPORTED(fmi3SerializeFMUState, fmi3FMUState, fmi3Byte[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3DeserializeFMUState, const fmi3Byte[], size_t, fmi3FMUState*)
GMP_FMI3_UNSUPPORTED(fmi3GetDirectionalDerivative, const fmi3ValueReference[], size_t,
                     const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[],
                     size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetAdjointDerivative, const fmi3ValueReference[], size_t,
                     const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[],
                     size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetIntervalDecimal, const fmi3ValueReference[], size_t, fmi3Float64[],
                     fmi3IntervalQualifier[])
GMP_FMI3_UNSUPPORTED(fmi3GetIntervalFraction, const fmi3ValueReference[], size_t, fmi3UInt64[],
                     fmi3UInt64[], fmi3IntervalQualifier[])
GMP_FMI3_UNSUPPORTED(fmi3GetShiftDecimal, const fmi3ValueReference[], size_t, fmi3Float64[])
GMP_FMI3_UNSUPPORTED(fmi3GetShiftFraction, const fmi3ValueReference[], size_t, fmi3UInt64[],
                     fmi3UInt64[])
GMP_FMI3_UNSUPPORTED(fmi3SetIntervalDecimal, const fmi3ValueReference[], size_t,
                     const fmi3Float64[])
GMP_FMI3_UNSUPPORTED(fmi3SetIntervalFraction, const fmi3ValueReference[], size_t,
                     const fmi3UInt64[], const fmi3UInt64[])
GMP_FMI3_UNSUPPORTED(fmi3SetShiftDecimal, const fmi3ValueReference[], size_t, const fmi3Float64[])
GMP_FMI3_UNSUPPORTED(fmi3SetShiftFraction, const fmi3ValueReference[], size_t, const fmi3UInt64[],
                     const fmi3UInt64[])
GMP_FMI3_UNSUPPORTED(fmi3UpdateDiscreteStates, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                     fmi3Boolean*, fmi3Boolean*, fmi3Float64*)
GMP_FMI3_UNSUPPORTED(fmi3CompletedIntegratorStep, fmi3Boolean, fmi3Boolean*, fmi3Boolean*)
GMP_FMI3_UNSUPPORTED(fmi3SetTime, fmi3Float64)
GMP_FMI3_UNSUPPORTED(fmi3SetContinuousStates, const fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetContinuousStateDerivatives, fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetEventIndicators, fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetContinuousStates, fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetNominalsOfContinuousStates, fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3GetNumberOfEventIndicators, size_t*)
GMP_FMI3_UNSUPPORTED(fmi3GetNumberOfContinuousStates, size_t*)
GMP_FMI3_UNSUPPORTED(fmi3GetOutputDerivatives, const fmi3ValueReference[], size_t,
                     const fmi3Int32[], fmi3Float64[], size_t)
GMP_FMI3_UNSUPPORTED(fmi3ActivateModelPartition, fmi3ValueReference, fmi3Float64)
#undef GMP_FMI3_UNSUPPORTED

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
  return unsupported(instance, "fmi3EnterEventMode");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
  return unsupported(instance, "fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
  return unsupported(instance, "fmi3ExitConfigurationMode");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
  return unsupported(instance, "fmi3EvaluateDiscreteStates");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
  return unsupported(instance, "fmi3EnterContinuousTimeMode");
}
fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
  return unsupported(instance, "fmi3EnterStepMode");
}

}  // extern "C"
