/*
 * FMI 3.0 wrapper (Model Exchange and Co-Simulation) around a model's generated C library,
 * compiled by `twbr export fmu` together with twbr_<model>.c and the generated
 * twbr_fmu_config.h, which defines the sizes, the model's functions, the start values of
 * the parameters and the instantiation token (see docs/fmu.md).
 *
 * Value references, in the order of modelDescription.xml:
 *   0                 time
 *   VR_X   .. +NX-1   the states x = [q, qr_dot]          (output, continuous, exact)
 *   VR_DX  .. +NX-1   their derivatives der(...)          (local, continuous)
 *   VR_U   .. +NU-1   the inputs u                        (input, continuous)
 *   VR_P   .. +NP-1   the model's parameters              (parameter, tunable)
 *   VR_OUT .. +3      kinetic_energy, potential_energy, energy = T + U, dissipated_power
 *   VR_STEP           rk4_step, the largest step of the Co-Simulation's RK4 (fixed)
 *
 * Co-Simulation integrates with the classical RK4 of `twbr simulate --method rk4`
 * (crates/twbr-sim/src/integrate/rk4.rs), in the same operations and order, with the
 * inputs held over the communication step; a step is cut into ceil(h / rk4_step) equal
 * substeps.
 *
 * Failures are reported through the FMI status and the logger only: nothing here writes to
 * stdout or stderr, calls exit or abort, or keeps global state.
 */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "twbr_fmu_config.h"

#define NQ TWBR_FMU_NQ
#define NK TWBR_FMU_NK
#define NU TWBR_FMU_NU
#define NP TWBR_FMU_NP
#define NX (NQ + NK)
/* C99 has no zero-length arrays: a model without inputs gets a buffer of one. */
#define NU_BUF (NU > 0 ? NU : 1)
#define NP_BUF (NP > 0 ? NP : 1)

#define VR_TIME 0u
#define VR_X 1u
#define VR_DX (VR_X + NX)
#define VR_U (VR_DX + NX)
#define VR_P (VR_U + NU)
#define VR_OUT (VR_P + NP)
#define N_OUT 4u
#define VR_STEP (VR_OUT + N_OUT)
#define N_VR (VR_STEP + 1u)

typedef enum {
    StateInstantiated,
    StateInitialization,
    StateEvent,
    StateContinuousTime,
    StateStep,
    StateTerminated,
    StateError
} Mode;

typedef struct {
    fmi3String name;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    fmi3Boolean logging_on;
    int co_simulation;
    Mode mode;
    double time;
    double x[NX];
    double u[NU_BUF];
    double p[NP_BUF];
    double rk4_step;
    /* q_dot and qr_ddot at (x, u, p) when `fresh`. */
    double dx[NX];
    int fresh;
} Instance;

static void log_message(Instance *c, fmi3Status status, const char *category,
                        const char *format, ...)
{
    char text[512];
    va_list args;
    if (c == NULL || c->log == NULL)
        return;
    if (status == fmi3OK && !c->logging_on)
        return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    c->log(c->env, status, category, text);
}

static fmi3Status fail(Instance *c, const char *format, const char *what)
{
    log_message(c, fmi3Error, "logStatusError", format, what);
    return fmi3Error;
}

static const char *state_name(fmi3ValueReference vr)
{
    return twbr_fmu_state_names[vr - VR_X];
}

/* The state derivative at (x, u, p) into dx: fmi3OK, or fmi3Error with a logged reason
 * (m(q) not positive definite, a non-finite state or result). */
static fmi3Status derivative(Instance *c, const double *x, double *dx, const char *where)
{
    int i, code;
    for (i = 0; i < NX; i++) {
        if (!isfinite(x[i])) {
            log_message(c, fmi3Error, "logStatusError",
                        "%s: the state %s = %g is not finite at t = %.17g", where,
                        twbr_fmu_state_names[i], x[i], c->time);
            return fmi3Error;
        }
    }
    code = TWBR_FMU_STATE_DERIVATIVE(x, x + NQ, c->u, c->p, dx, dx + NQ);
    if (code == 1) {
        log_message(c, fmi3Error, "logStatusError",
                    "%s: the mass matrix m(q) is not positive definite at t = %.17g", where,
                    c->time);
        return fmi3Error;
    }
    if (code != 0) {
        log_message(c, fmi3Error, "logStatusError",
                    "%s: the state derivative is not finite at t = %.17g", where, c->time);
        return fmi3Error;
    }
    return fmi3OK;
}

static fmi3Status fresh_derivative(Instance *c, const char *where)
{
    fmi3Status s;
    if (c->fresh)
        return fmi3OK;
    s = derivative(c, c->x, c->dx, where);
    if (s == fmi3OK)
        c->fresh = 1;
    return s;
}

static void set_defaults(Instance *c)
{
    int i;
    c->time = 0.0;
    for (i = 0; i < NX; i++)
        c->x[i] = 0.0;
    for (i = 0; i < NU_BUF; i++)
        c->u[i] = 0.0;
    for (i = 0; i < NP; i++)
        c->p[i] = twbr_fmu_param_start[i];
    c->rk4_step = TWBR_FMU_RK4_STEP;
    c->fresh = 0;
}

static Instance *instantiate(fmi3String name, fmi3String token, fmi3Boolean logging_on,
                             fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                             int co_simulation)
{
    Instance *c;
    Instance probe;
    probe.log = log;
    probe.env = env;
    probe.logging_on = logging_on;
    if (token == NULL || strcmp(token, TWBR_FMU_TOKEN) != 0) {
        log_message(&probe, fmi3Error, "logStatusError",
                    "instantiate: the instantiation token '%s' is not this FMU's",
                    token == NULL ? "(null)" : token);
        return NULL;
    }
    c = (Instance *)calloc(1, sizeof(Instance));
    if (c == NULL) {
        log_message(&probe, fmi3Error, "logStatusError", "instantiate: out of memory%s", "");
        return NULL;
    }
    c->name = name;
    c->env = env;
    c->log = log;
    c->logging_on = logging_on;
    c->co_simulation = co_simulation;
    c->mode = StateInstantiated;
    set_defaults(c);
    return c;
}

/* ---- Common functions ------------------------------------------------------------- */

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                               size_t nCategories, const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    if (instance == NULL)
        return fmi3Error;
    ((Instance *)instance)->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)resourcePath;
    (void)visible;
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment,
                       logMessage, 0);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    Instance probe;
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed || nRequiredIntermediateVariables > 0) {
        probe.log = logMessage;
        probe.env = instanceEnvironment;
        probe.logging_on = loggingOn;
        log_message(&probe, fmi3Error, "logStatusError",
                    "instantiate: this FMU has no event mode and no intermediate "
                    "variables%s",
                    "");
        return NULL;
    }
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment,
                       logMessage, 1);
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    Instance probe;
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    probe.log = logMessage;
    probe.env = instanceEnvironment;
    probe.logging_on = loggingOn;
    log_message(&probe, fmi3Error, "logStatusError",
                "instantiate: Scheduled Execution is not supported%s", "");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    free(instance);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    Instance *c = (Instance *)instance;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (c == NULL)
        return fmi3Error;
    if (c->mode != StateInstantiated)
        return fail(c, "%s: not in the instantiated state", "fmi3EnterInitializationMode");
    if (!isfinite(startTime))
        return fail(c, "%s: the start time is not finite", "fmi3EnterInitializationMode");
    c->time = startTime;
    c->mode = StateInitialization;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (c->mode != StateInitialization)
        return fail(c, "%s: not in initialization mode", "fmi3ExitInitializationMode");
    if (fresh_derivative(c, "fmi3ExitInitializationMode") != fmi3OK) {
        c->mode = StateError;
        return fmi3Error;
    }
    c->mode = c->co_simulation ? StateStep : StateEvent;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (c->co_simulation)
        return fail(c, "%s: this FMU's Co-Simulation has no event mode", "fmi3EnterEventMode");
    if (c->mode != StateContinuousTime && c->mode != StateEvent)
        return fail(c, "%s: not in continuous-time mode", "fmi3EnterEventMode");
    c->mode = StateEvent;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    c->mode = StateTerminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    set_defaults(c);
    c->mode = StateInstantiated;
    return fmi3OK;
}

/* ---- Getting and setting variables ------------------------------------------------ */

static int configurable(const Instance *c)
{
    return c->mode == StateInstantiated || c->mode == StateInitialization;
}

static fmi3Status get_output(Instance *c, fmi3ValueReference vr, double *value)
{
    double kinetic = 0.0, potential = 0.0, dissipation = 0.0;
    TWBR_FMU_ENERGY(c->x, c->x + NQ, c->p, &kinetic, &potential, &dissipation);
    switch (vr - VR_OUT) {
    case 0:
        *value = kinetic;
        break;
    case 1:
        *value = potential;
        break;
    case 2:
        *value = kinetic + potential;
        break;
    default:
        *value = dissipation;
        break;
    }
    if (!isfinite(*value)) {
        log_message(c, fmi3Error, "logStatusError",
                    "fmi3GetFloat64: the energy output %u is not finite at t = %.17g",
                    (unsigned)(vr - VR_OUT), c->time);
        return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    Instance *c = (Instance *)instance;
    size_t i;
    if (c == NULL)
        return fmi3Error;
    if (nValues != nValueReferences)
        return fail(c, "%s: one value per value reference", "fmi3GetFloat64");
    if (c->mode == StateError)
        return fail(c, "%s: the instance is in the error state", "fmi3GetFloat64");
    for (i = 0; i < nValueReferences; i++) {
        fmi3ValueReference vr = valueReferences[i];
        if (vr == VR_TIME) {
            values[i] = c->time;
        } else if (vr < VR_DX) {
            values[i] = c->x[vr - VR_X];
        } else if (vr < VR_U) {
            if (fresh_derivative(c, "fmi3GetFloat64") != fmi3OK)
                return fmi3Error;
            values[i] = c->dx[vr - VR_DX];
        } else if (vr < VR_P) {
            values[i] = c->u[vr - VR_U];
        } else if (vr < VR_OUT) {
            values[i] = c->p[vr - VR_P];
        } else if (vr < VR_STEP) {
            if (get_output(c, vr, &values[i]) != fmi3OK)
                return fmi3Error;
        } else if (vr == VR_STEP) {
            values[i] = c->rk4_step;
        } else {
            log_message(c, fmi3Error, "logStatusError",
                        "fmi3GetFloat64: unknown value reference %u", (unsigned)vr);
            return fmi3Error;
        }
    }
    return fmi3OK;
}

static fmi3Status set_one(Instance *c, fmi3ValueReference vr, double v)
{
    if (vr == VR_TIME || (vr >= VR_DX && vr < VR_U) || (vr >= VR_OUT && vr < VR_STEP)) {
        log_message(c, fmi3Error, "logStatusError",
                    "fmi3SetFloat64: value reference %u is calculated, it cannot be set",
                    (unsigned)vr);
        return fmi3Error;
    }
    if (vr >= N_VR) {
        log_message(c, fmi3Error, "logStatusError",
                    "fmi3SetFloat64: unknown value reference %u", (unsigned)vr);
        return fmi3Error;
    }
    if (!isfinite(v)) {
        log_message(c, fmi3Error, "logStatusError", "fmi3SetFloat64: %s = %g is not finite",
                    vr < VR_DX   ? state_name(vr)
                    : vr < VR_P  ? twbr_fmu_input_names[vr - VR_U]
                    : vr < VR_OUT ? twbr_fmu_param_names[vr - VR_P]
                                 : "rk4_step",
                    v);
        return fmi3Error;
    }
    if (vr < VR_DX) {
        if (!configurable(c) && !(c->mode == StateContinuousTime || c->mode == StateEvent))
            return fail(c, "fmi3SetFloat64: the state %s can be set before stepping only",
                        state_name(vr));
        c->x[vr - VR_X] = v;
    } else if (vr < VR_P) {
        c->u[vr - VR_U] = v;
    } else if (vr < VR_OUT) {
        size_t k = vr - VR_P;
        if (twbr_fmu_param_positive[k] && !(v > 0.0)) {
            log_message(c, fmi3Error, "logStatusError",
                        "fmi3SetFloat64: parameter %s must be positive, got %g",
                        twbr_fmu_param_names[k], v);
            return fmi3Error;
        }
        c->p[k] = v;
    } else {
        if (!configurable(c))
            return fail(c, "fmi3SetFloat64: %s is fixed after initialization", "rk4_step");
        if (!(v > 0.0))
            return fail(c, "fmi3SetFloat64: %s must be positive", "rk4_step");
        c->rk4_step = v;
    }
    c->fresh = 0;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    Instance *c = (Instance *)instance;
    size_t i;
    if (c == NULL)
        return fmi3Error;
    if (nValues != nValueReferences)
        return fail(c, "%s: one value per value reference", "fmi3SetFloat64");
    if (c->mode == StateError || c->mode == StateTerminated)
        return fail(c, "%s: the instance is in the error or terminated state",
                    "fmi3SetFloat64");
    for (i = 0; i < nValueReferences; i++) {
        if (set_one(c, valueReferences[i], values[i]) != fmi3OK)
            return fmi3Error;
    }
    return fmi3OK;
}

/* The variable types this FMU does not have. */
#define NO_VARIABLES(fn, type)                                                                 \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                  size_t nValueReferences, type values[], size_t nValues)                     \
    {                                                                                          \
        (void)valueReferences;                                                                 \
        (void)values;                                                                          \
        (void)nValues;                                                                         \
        if (nValueReferences == 0)                                                             \
            return fmi3OK;                                                                     \
        return fail((Instance *)instance, "%s: this FMU has no such variable", #fn);          \
    }

NO_VARIABLES(fmi3GetFloat32, fmi3Float32)
NO_VARIABLES(fmi3GetInt8, fmi3Int8)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8)
NO_VARIABLES(fmi3GetInt16, fmi3Int16)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16)
NO_VARIABLES(fmi3GetInt32, fmi3Int32)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32)
NO_VARIABLES(fmi3GetInt64, fmi3Int64)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64)
NO_VARIABLES(fmi3GetBoolean, fmi3Boolean)
NO_VARIABLES(fmi3GetString, fmi3String)
NO_VARIABLES(fmi3SetFloat32, const fmi3Float32)
NO_VARIABLES(fmi3SetInt8, const fmi3Int8)
NO_VARIABLES(fmi3SetUInt8, const fmi3UInt8)
NO_VARIABLES(fmi3SetInt16, const fmi3Int16)
NO_VARIABLES(fmi3SetUInt16, const fmi3UInt16)
NO_VARIABLES(fmi3SetInt32, const fmi3Int32)
NO_VARIABLES(fmi3SetUInt32, const fmi3UInt32)
NO_VARIABLES(fmi3SetInt64, const fmi3Int64)
NO_VARIABLES(fmi3SetUInt64, const fmi3UInt64)
NO_VARIABLES(fmi3SetBoolean, const fmi3Boolean)
NO_VARIABLES(fmi3SetString, const fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nValueReferences == 0)
        return fmi3OK;
    return fail((Instance *)instance, "%s: this FMU has no such variable", "fmi3GetBinary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nValueReferences == 0)
        return fmi3OK;
    return fail((Instance *)instance, "%s: this FMU has no such variable", "fmi3SetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)valueReferences;
    (void)values;
    if (nValueReferences == 0)
        return fmi3OK;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)valueReferences;
    (void)values;
    if (nValueReferences == 0)
        return fmi3OK;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3SetClock");
}

/* ---- Not supported (the capability flags of modelDescription.xml say so) ----------- */

#define UNSUPPORTED(fn, args)                                                                  \
    fmi3Status fn args                                                                         \
    {                                                                                          \
        return fail((Instance *)instance, "%s is not supported by this FMU", #fn);            \
    }

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3GetVariableDependencies");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)FMUState;
    return fail((Instance *)instance, "%s is not supported by this FMU", "fmi3GetFMUState");
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    (void)FMUState;
    return fail((Instance *)instance, "%s is not supported by this FMU", "fmi3SetFMUState");
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)FMUState;
    return fail((Instance *)instance, "%s is not supported by this FMU", "fmi3FreeFMUState");
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size)
{
    (void)FMUState;
    (void)size;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    (void)FMUState;
    (void)serializedState;
    (void)size;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    (void)serializedState;
    (void)size;
    (void)FMUState;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3DeserializeFMUState");
}

#define DERIVATIVE_ARGS                                                                        \
    (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,             \
     const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],              \
     size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)

fmi3Status fmi3GetDirectionalDerivative DERIVATIVE_ARGS
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative DERIVATIVE_ARGS
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3GetAdjointDerivative");
}

UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance instance))
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance instance))

#define CLOCK_ARGS(...) (fmi3Instance instance, const fmi3ValueReference valueReferences[],       \
                         size_t nValueReferences, __VA_ARGS__)

fmi3Status fmi3GetIntervalDecimal CLOCK_ARGS(fmi3Float64 intervals[],
                                             fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction CLOCK_ARGS(fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                              fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal CLOCK_ARGS(fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction CLOCK_ARGS(fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal CLOCK_ARGS(const fmi3Float64 intervals[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction CLOCK_ARGS(const fmi3UInt64 counters[],
                                              const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal CLOCK_ARGS(const fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction CLOCK_ARGS(const fmi3UInt64 counters[],
                                           const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return fail((Instance *)instance, "%s: this FMU has no clocks", "fmi3SetShiftFraction");
}

UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance instance))

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3ActivateModelPartition");
}

/* ---- Model Exchange --------------------------------------------------------------- */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (c->mode != StateEvent)
        return fail(c, "%s: not in event mode", "fmi3UpdateDiscreteStates");
    /* No discrete states, no events: nothing changes. */
    if (discreteStatesNeedUpdate)
        *discreteStatesNeedUpdate = fmi3False;
    if (terminateSimulation)
        *terminateSimulation = fmi3False;
    if (nominalsOfContinuousStatesChanged)
        *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged)
        *valuesOfContinuousStatesChanged = fmi3False;
    if (nextEventTimeDefined)
        *nextEventTimeDefined = fmi3False;
    if (nextEventTime)
        *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (c->mode != StateEvent)
        return fail(c, "%s: not in event mode", "fmi3EnterContinuousTimeMode");
    c->mode = StateContinuousTime;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    Instance *c = (Instance *)instance;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL)
        return fmi3Error;
    if (enterEventMode)
        *enterEventMode = fmi3False;
    if (terminateSimulation)
        *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (!isfinite(time))
        return fail(c, "%s: the time is not finite", "fmi3SetTime");
    c->time = time;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    Instance *c = (Instance *)instance;
    size_t i;
    if (c == NULL)
        return fmi3Error;
    if (nContinuousStates != NX)
        return fail(c, "%s: wrong number of states", "fmi3SetContinuousStates");
    for (i = 0; i < NX; i++) {
        if (!isfinite(continuousStates[i])) {
            log_message(c, fmi3Error, "logStatusError",
                        "fmi3SetContinuousStates: the state %s = %g is not finite at t = "
                        "%.17g",
                        twbr_fmu_state_names[i], continuousStates[i], c->time);
            return fmi3Error;
        }
    }
    memcpy(c->x, continuousStates, sizeof c->x);
    c->fresh = 0;
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (nContinuousStates != NX)
        return fail(c, "%s: wrong number of states", "fmi3GetContinuousStateDerivatives");
    if (fresh_derivative(c, "fmi3GetContinuousStateDerivatives") != fmi3OK)
        return fmi3Error;
    memcpy(derivatives, c->dx, sizeof c->dx);
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    (void)eventIndicators;
    if (nEventIndicators == 0)
        return fmi3OK;
    return fail((Instance *)instance, "%s: this FMU has no event indicators",
                "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    if (nContinuousStates != NX)
        return fail(c, "%s: wrong number of states", "fmi3GetContinuousStates");
    memcpy(continuousStates, c->x, sizeof c->x);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    size_t i;
    if (instance == NULL)
        return fmi3Error;
    if (nContinuousStates != NX)
        return fail((Instance *)instance, "%s: wrong number of states",
                    "fmi3GetNominalsOfContinuousStates");
    for (i = 0; i < NX; i++)
        nominals[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    if (instance == NULL)
        return fmi3Error;
    *nEventIndicators = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    if (instance == NULL)
        return fmi3Error;
    *nContinuousStates = NX;
    return fmi3OK;
}

/* ---- Co-Simulation ---------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (c == NULL)
        return fmi3Error;
    return fail(c, "%s: this FMU's Co-Simulation has no event mode", "fmi3EnterStepMode");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return fail((Instance *)instance, "%s is not supported by this FMU",
                "fmi3GetOutputDerivatives");
}

/* One classical RK4 step of size h from c->x (crates/twbr-sim/src/integrate/rk4.rs). */
static fmi3Status rk4_step(Instance *c, double h)
{
    double k1[NX], k2[NX], k3[NX], k4[NX], tmp[NX];
    int i;
    if (derivative(c, c->x, k1, "fmi3DoStep") != fmi3OK)
        return fmi3Error;
    for (i = 0; i < NX; i++)
        tmp[i] = c->x[i] + 0.5 * h * k1[i];
    if (derivative(c, tmp, k2, "fmi3DoStep") != fmi3OK)
        return fmi3Error;
    for (i = 0; i < NX; i++)
        tmp[i] = c->x[i] + 0.5 * h * k2[i];
    if (derivative(c, tmp, k3, "fmi3DoStep") != fmi3OK)
        return fmi3Error;
    for (i = 0; i < NX; i++)
        tmp[i] = c->x[i] + h * k3[i];
    if (derivative(c, tmp, k4, "fmi3DoStep") != fmi3OK)
        return fmi3Error;
    for (i = 0; i < NX; i++)
        tmp[i] = c->x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    for (i = 0; i < NX; i++) {
        if (!isfinite(tmp[i])) {
            log_message(c, fmi3Error, "logStatusError",
                        "fmi3DoStep: the state %s became non-finite at t = %.17g",
                        twbr_fmu_state_names[i], c->time + h);
            return fmi3Error;
        }
    }
    memcpy(c->x, tmp, sizeof tmp);
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    Instance *c = (Instance *)instance;
    double h, t0 = currentCommunicationPoint;
    long n, k;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL)
        return fmi3Error;
    if (eventHandlingNeeded)
        *eventHandlingNeeded = fmi3False;
    if (terminateSimulation)
        *terminateSimulation = fmi3False;
    if (earlyReturn)
        *earlyReturn = fmi3False;
    if (lastSuccessfulTime)
        *lastSuccessfulTime = c->time;
    if (c->mode != StateStep)
        return fail(c, "%s: not in step mode", "fmi3DoStep");
    if (!isfinite(communicationStepSize) || !(communicationStepSize > 0.0))
        return fail(c, "%s: the communication step size must be positive and finite",
                    "fmi3DoStep");
    /* Substeps of equal size, none longer than rk4_step (a step that is rk4_step up to
     * rounding is one substep). */
    n = (long)ceil(communicationStepSize / c->rk4_step * (1.0 - 1e-12));
    if (n < 1)
        n = 1;
    h = communicationStepSize / (double)n;
    c->fresh = 0;
    for (k = 0; k < n; k++) {
        if (rk4_step(c, h) != fmi3OK) {
            c->mode = StateError;
            if (terminateSimulation)
                *terminateSimulation = fmi3True;
            return fmi3Error;
        }
        c->time = (k + 1 == n) ? t0 + communicationStepSize : t0 + (double)(k + 1) * h;
        if (lastSuccessfulTime)
            *lastSuccessfulTime = c->time;
    }
    return fmi3OK;
}
