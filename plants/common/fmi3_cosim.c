/*
 * fmi3_cosim.c - the FMI 3.0 co-simulation wrapper of the lspi plants: the same PlantModel
 * (plant_model.h) as fmi2_cosim.c, exported through the FMI 3.0 C API.
 *
 * - a state machine (instantiated -> initialization mode -> step mode -> terminated, plus error
 *   and fatal); a call in a state where the standard does not allow it returns fmi3Error with a
 *   log message;
 * - checked access to variables: PLANT_REAL variables are fmi3Float64, PLANT_INTEGER ones (the
 *   sub-step count, an Integer input) fmi3Int32, the 32-bit signed integer that FMI 2.0's Integer
 *   was, and PLANT_BOOLEAN ones (a switch input) fmi3Boolean, so the same model table serves both
 *   wrappers. Unknown value references, wrong types, nValues != nvr (no
 *   arrays), setting outputs, fixed parameters after initialization, NaN/Inf and out-of-range
 *   values return fmi3Error, and nothing is written unless every element is valid;
 * - the independent variable time has the value reference n_variables (one past the model's
 *   table), read-only, so that model.c needs nothing FMI 3.0 specific;
 * - fmi3DoStep: plant_integrate.h, the code fmi2_cosim.c runs, so both versions of a plant give
 *   the same trajectory bit for bit. It never asks for event handling, never terminates the
 *   simulation, never returns early.
 *
 * Not offered (fmi3Error and a log message): Model Exchange and Scheduled Execution
 * instantiation (NULL), event mode, configuration mode, clocks, intermediate update, FMU state
 * get/set/serialize, directional and adjoint derivatives, output derivatives, variable
 * dependencies, and the types Float32, Int8..UInt64 but Int32, String and Binary (the plants
 * have none).
 *
 * What it shares with the FMI 2.0 wrappers (the instance, logging, the state machine's checks, start
 * values, the checks on a value set) lives in plant_wrapper.h. FMI 3.0 passes log messages as plain text (no printf format) and has no memory callbacks: the
 * instance is allocated with calloc.
 */
#include "fmi3Functions.h"
#include "plant_integrate.h"

#define WRAPPER_STATUS fmi3Status
#define WRAPPER_OK fmi3OK
#define WRAPPER_ERROR fmi3Error
#define WRAPPER_FATAL fmi3Fatal
#define WRAPPER_INTEGER fmi3Int32
#define WRAPPER_HANDLE_TYPE fmi3Instance
#define WRAPPER_HANDLE instance
#define WRAPPER_CALLBACK_FIELDS                                                                    \
    fmi3InstanceEnvironment environment;                                                           \
    fmi3LogMessageCallback log_message;                                                            \
    char *instance_name; /* owned copy; NULL for the probe */
#define WRAPPER_MAGIC 0x6c737033u /* "lsp3" */
#define WRAPPER_STEP_STATE_NAME "step mode"
#define WRAPPER_INSTANTIATE "fmi3InstantiateCoSimulation"
#define WRAPPER_EXIT_INITIALIZATION "fmi3ExitInitializationMode"
#define WRAPPER_RESET "fmi3Reset"
#define ST_STEP_MODE ST_STEP_COMPLETE
#define ST_RUNNING ST_STEP_MODE
#define ST_PARAMETERS_SETTABLE ST_SETTABLE /* no event mode: tunable ones between any two steps */
#include "plant_wrapper.h"

/* FMI 3.0 log messages are plain text, not a printf format. */
static void vlog(const Instance *inst, fmi3Status status, int category, const char *fmt,
                 va_list args) {
    char text[768];
    if (inst == NULL || inst->log_message == NULL) return;
    if (category != CAT_ERROR && !(inst->logging_on && inst->category_on[category])) return;
    vsnprintf(text, sizeof text, fmt, args);
    inst->log_message(inst->environment, status, category_names[category], text);
}

/* FMI 3.0 getters and setters carry nValues, the number of values over all (array) variables;
 * with scalars only it must equal nValueReferences. */
#define REQUIRE_SCALARS(fn, nvr, nvalues)                                                          \
    if ((nvalues) != (nvr))                                                                        \
    return fail(inst, "%s: nValues (%zu) differs from nValueReferences (%zu); %s has no arrays.",  \
                fn, (size_t)(nvalues), (size_t)(nvr), inst->model->model_identifier)

/* ------------------------------------------------------------------------- */
/* version, logging, instantiation                                           */
/* ------------------------------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    ENTER("fmi3SetDebugLogging", ST_ANY_BUT_FATAL);
    return set_debug_logging(inst, "fmi3SetDebugLogging", loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    const PlantModel *m = &plant_model;
    Instance probe; /* lets the checks below log before anything is allocated */
    Instance *inst;
    size_t len;

    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* allowed, never used: fmi3DoStep always completes the step */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;

    memset(&probe, 0, sizeof probe);
    probe.magic = WRAPPER_MAGIC;
    probe.model = m;
    probe.environment = instanceEnvironment;
    probe.log_message = logMessage;

    if (instanceName == NULL || instanceName[0] == '\0') {
        fail(&probe, "fmi3InstantiateCoSimulation: instanceName must be a non-empty string.");
        return NULL;
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, m->guid) != 0) {
        fail(&probe,
             "fmi3InstantiateCoSimulation: instantiationToken '%s' does not match the binary's "
             "'%s'.",
             instantiationToken ? instantiationToken : "(null)", m->guid);
        return NULL;
    }
    if (eventModeUsed) {
        fail(&probe, "fmi3InstantiateCoSimulation: %s has no event mode (hasEventMode=\"false\"); "
                     "instantiate it with eventModeUsed = fmi3False.",
             m->model_identifier);
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        fail(&probe, "fmi3InstantiateCoSimulation: %s provides no intermediate update "
                     "(providesIntermediateUpdate=\"false\"), got %zu required intermediate "
                     "variables.",
             m->model_identifier, nRequiredIntermediateVariables);
        return NULL;
    }
    if (m->n_variables + 1 > PLANT_MAX_VARIABLES || m->n_states > PLANT_MAX_STATES) {
        fail(&probe, "fmi3InstantiateCoSimulation: model table exceeds the wrapper's limits.");
        return NULL;
    }

    inst = (Instance *)calloc(1, sizeof *inst);
    len = strlen(instanceName) + 1;
    if (inst != NULL) inst->instance_name = (char *)calloc(len, 1);
    if (inst == NULL || inst->instance_name == NULL) {
        log_fatal(&probe, "fmi3InstantiateCoSimulation: out of memory.");
        free(inst);
        return NULL;
    }
    memcpy(inst->instance_name, instanceName, len);
    inst->magic = WRAPPER_MAGIC;
    inst->model = m;
    inst->environment = instanceEnvironment;
    inst->log_message = logMessage;
    inst->logging_on = loggingOn ? 1 : 0;
    for (int k = 0; k < N_CATEGORIES; ++k) inst->category_on[k] = 1;
    inst->state = ST_INSTANTIATED;
    set_start_values(inst);
    log_calls(inst, "fmi3InstantiateCoSimulation: %s", m->model_identifier);
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    Instance probe;
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    memset(&probe, 0, sizeof probe);
    probe.model = &plant_model;
    probe.environment = instanceEnvironment;
    probe.log_message = logMessage;
    fail(&probe, "fmi3InstantiateModelExchange: %s is a Co-Simulation FMU only.",
         plant_model.model_identifier);
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    Instance probe;
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    memset(&probe, 0, sizeof probe);
    probe.model = &plant_model;
    probe.environment = instanceEnvironment;
    probe.log_message = logMessage;
    fail(&probe, "fmi3InstantiateScheduledExecution: %s is a Co-Simulation FMU only.",
         plant_model.model_identifier);
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *inst = as_instance(instance);
    if (inst == NULL) return;
    log_calls(inst, "fmi3FreeInstance");
    free(inst->instance_name);
    inst->magic = 0;
    free(inst);
}

/* ------------------------------------------------------------------------- */
/* initialization, termination, reset                                        */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    ENTER("fmi3EnterInitializationMode", ST_INSTANTIATED);
    (void)toleranceDefined; /* fixed-step integration: the tolerance is not used */
    (void)tolerance;
    if (!isfinite(startTime))
        return fail(inst, "fmi3EnterInitializationMode: startTime is not finite (%g).", startTime);
    if (stopTimeDefined && !(isfinite(stopTime) && stopTime >= startTime))
        return fail(inst,
                    "fmi3EnterInitializationMode: stopTime %g is not finite or before startTime "
                    "%g.",
                    stopTime, startTime);
    inst->time = startTime;
    inst->stop_time_defined = stopTimeDefined ? 1 : 0;
    inst->stop_time = stopTime;
    inst->state = ST_INITIALIZATION;
    apply_initial_state(inst);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    ENTER("fmi3ExitInitializationMode", ST_INITIALIZATION);
    apply_initial_state(inst);
    inst->state = ST_STEP_MODE; /* no event mode: straight to step mode */
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    ENTER("fmi3Terminate", ST_STEP_MODE);
    inst->state = ST_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    ENTER("fmi3Reset", ST_ANY_BUT_FATAL);
    set_start_values(inst);
    inst->state = ST_INSTANTIATED;
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* getting and setting values                                                */
/* ------------------------------------------------------------------------- */

static const char *type_name(PlantType t) {
    return t == PLANT_REAL ? "Float64" : (t == PLANT_INTEGER ? "Int32" : "Boolean");
}

/* The value reference of the independent variable time. */
static fmi3ValueReference time_vr(const Instance *inst) {
    return (fmi3ValueReference)inst->model->n_variables;
}

/* fmi3OK if vr is a variable of type `type` (time counts as Float64 when `with_time`). */
static fmi3Status check_vr(Instance *inst, const char *fn, fmi3ValueReference vr, PlantType type,
                           int with_time) {
    const PlantModel *m = inst->model;
    if (vr == time_vr(inst)) {
        if (with_time && type == PLANT_REAL) return fmi3OK;
        return fail(inst, "%s: value reference %u is the independent variable time (Float64%s).",
                    fn, vr, with_time ? "" : ", read-only");
    }
    if (vr >= m->n_variables)
        return fail(inst, "%s: unknown value reference %u (%s has value references 0..%zu).", fn,
                    vr, m->model_identifier, m->n_variables);
    if (m->variables[vr].type != type)
        return fail(inst, "%s: value reference %u ('%s') has type %s, not %s.", fn, vr,
                    m->variables[vr].name, type_name(m->variables[vr].type), type_name(type));
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    ENTER("fmi3GetFloat64", ST_GETTABLE);
    REQUIRE_ARRAY("fmi3GetFloat64", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3GetFloat64", "values", values, nValues);
    REQUIRE_SCALARS("fmi3GetFloat64", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i)
        if (check_vr(inst, "fmi3GetFloat64", valueReferences[i], PLANT_REAL, 1) != fmi3OK)
            return fmi3Error;
    for (size_t i = 0; i < nValueReferences; ++i)
        values[i] = valueReferences[i] == time_vr(inst) ? inst->time : inst->real[valueReferences[i]];
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues) {
    ENTER("fmi3GetInt32", ST_GETTABLE);
    REQUIRE_ARRAY("fmi3GetInt32", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3GetInt32", "values", values, nValues);
    REQUIRE_SCALARS("fmi3GetInt32", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i)
        if (check_vr(inst, "fmi3GetInt32", valueReferences[i], PLANT_INTEGER, 0) != fmi3OK)
            return fmi3Error;
    for (size_t i = 0; i < nValueReferences; ++i) values[i] = inst->integer[valueReferences[i]];
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    ENTER("fmi3SetFloat64", ST_SETTABLE);
    REQUIRE_ARRAY("fmi3SetFloat64", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3SetFloat64", "values", values, nValues);
    REQUIRE_SCALARS("fmi3SetFloat64", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i) {
        if (check_vr(inst, "fmi3SetFloat64", valueReferences[i], PLANT_REAL, 0) != fmi3OK)
            return fmi3Error;
        if (check_settable(inst, "fmi3SetFloat64", valueReferences[i], values[i]) != fmi3OK)
            return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; ++i) inst->real[valueReferences[i]] = values[i];
    if (inst->state == ST_INITIALIZATION) apply_initial_state(inst);
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues) {
    ENTER("fmi3SetInt32", ST_SETTABLE);
    REQUIRE_ARRAY("fmi3SetInt32", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3SetInt32", "values", values, nValues);
    REQUIRE_SCALARS("fmi3SetInt32", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i) {
        if (check_vr(inst, "fmi3SetInt32", valueReferences[i], PLANT_INTEGER, 0) != fmi3OK)
            return fmi3Error;
        if (check_settable(inst, "fmi3SetInt32", valueReferences[i], (double)values[i]) != fmi3OK)
            return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; ++i) {
        inst->integer[valueReferences[i]] = values[i];
        inst->real[valueReferences[i]] = (double)values[i]; /* the model reads Integer inputs from v */
    }
    return fmi3OK;
}

/* PLANT_BOOLEAN variables (a switch input) are fmi3Boolean; the wrapper keeps them as 0 / 1 in
 * `integer` and as 0.0 / 1.0 in `real`, where the model reads them, as the FMI 2.0 wrappers do. */
fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues) {
    ENTER("fmi3GetBoolean", ST_GETTABLE);
    REQUIRE_ARRAY("fmi3GetBoolean", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3GetBoolean", "values", values, nValues);
    REQUIRE_SCALARS("fmi3GetBoolean", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i)
        if (check_vr(inst, "fmi3GetBoolean", valueReferences[i], PLANT_BOOLEAN, 0) != fmi3OK)
            return fmi3Error;
    for (size_t i = 0; i < nValueReferences; ++i) values[i] = inst->integer[valueReferences[i]] != 0;
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues) {
    ENTER("fmi3SetBoolean", ST_SETTABLE);
    REQUIRE_ARRAY("fmi3SetBoolean", "valueReferences", valueReferences, nValueReferences);
    REQUIRE_ARRAY("fmi3SetBoolean", "values", values, nValues);
    REQUIRE_SCALARS("fmi3SetBoolean", nValueReferences, nValues);
    for (size_t i = 0; i < nValueReferences; ++i) {
        if (check_vr(inst, "fmi3SetBoolean", valueReferences[i], PLANT_BOOLEAN, 0) != fmi3OK)
            return fmi3Error;
        if (check_settable(inst, "fmi3SetBoolean", valueReferences[i], values[i] ? 1.0 : 0.0) != fmi3OK)
            return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; ++i) {
        inst->integer[valueReferences[i]] = values[i] ? 1 : 0;
        inst->real[valueReferences[i]] = values[i] ? 1.0 : 0.0; /* the model reads Boolean inputs from v */
    }
    return fmi3OK;
}

/* The types the plants have no variables of: any value reference given is wrong. */
#define NO_VARIABLES_OF_TYPE(fn, type_text, states, value_type, const_)                           \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],               \
                  size_t nValueReferences, const_ value_type values[], size_t nValues) {           \
        ENTER(#fn, states);                                                                        \
        (void)values;                                                                              \
        (void)nValues;                                                                             \
        REQUIRE_ARRAY(#fn, "valueReferences", valueReferences, nValueReferences);                  \
        if (nValueReferences > 0)                                                                  \
            return fail(inst, "%s: %s has no " type_text " variables (value reference %u).", #fn, \
                        inst->model->model_identifier, valueReferences[0]);                        \
        return fmi3OK;                                                                             \
    }

#define NOTHING
NO_VARIABLES_OF_TYPE(fmi3GetFloat32, "Float32", ST_GETTABLE, fmi3Float32, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetInt8, "Int8", ST_GETTABLE, fmi3Int8, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetUInt8, "UInt8", ST_GETTABLE, fmi3UInt8, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetInt16, "Int16", ST_GETTABLE, fmi3Int16, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetUInt16, "UInt16", ST_GETTABLE, fmi3UInt16, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetUInt32, "UInt32", ST_GETTABLE, fmi3UInt32, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetInt64, "Int64", ST_GETTABLE, fmi3Int64, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetUInt64, "UInt64", ST_GETTABLE, fmi3UInt64, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3GetString, "String", ST_GETTABLE, fmi3String, NOTHING)
NO_VARIABLES_OF_TYPE(fmi3SetFloat32, "Float32", ST_SETTABLE, fmi3Float32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt8, "Int8", ST_SETTABLE, fmi3Int8, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt8, "UInt8", ST_SETTABLE, fmi3UInt8, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt16, "Int16", ST_SETTABLE, fmi3Int16, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt16, "UInt16", ST_SETTABLE, fmi3UInt16, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt32, "UInt32", ST_SETTABLE, fmi3UInt32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt64, "Int64", ST_SETTABLE, fmi3Int64, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt64, "UInt64", ST_SETTABLE, fmi3UInt64, const)
NO_VARIABLES_OF_TYPE(fmi3SetString, "String", ST_SETTABLE, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
    ENTER("fmi3GetBinary", ST_GETTABLE);
    (void)valueSizes;
    (void)values;
    (void)nValues;
    REQUIRE_ARRAY("fmi3GetBinary", "valueReferences", valueReferences, nValueReferences);
    if (nValueReferences > 0)
        return fail(inst, "fmi3GetBinary: %s has no Binary variables (value reference %u).",
                    inst->model->model_identifier, valueReferences[0]);
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    ENTER("fmi3SetBinary", ST_SETTABLE);
    (void)valueSizes;
    (void)values;
    (void)nValues;
    REQUIRE_ARRAY("fmi3SetBinary", "valueReferences", valueReferences, nValueReferences);
    if (nValueReferences > 0)
        return fail(inst, "fmi3SetBinary: %s has no Binary variables (value reference %u).",
                    inst->model->model_identifier, valueReferences[0]);
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* co-simulation                                                             */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    const double t = currentCommunicationPoint, h = communicationStepSize;
    double x[PLANT_MAX_STATES];
    const PlantModel *m;
    ENTER("fmi3DoStep", ST_STEP_MODE);
    (void)noSetFMUStatePriorToCurrentPoint;
    m = inst->model;
    REQUIRE_ARRAY("fmi3DoStep", "eventHandlingNeeded", eventHandlingNeeded, 1);
    REQUIRE_ARRAY("fmi3DoStep", "terminateSimulation", terminateSimulation, 1);
    REQUIRE_ARRAY("fmi3DoStep", "earlyReturn", earlyReturn, 1);
    REQUIRE_ARRAY("fmi3DoStep", "lastSuccessfulTime", lastSuccessfulTime, 1);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->time;

    if (!isfinite(h) || !(h > 0.0))
        return fail(inst, "fmi3DoStep: communicationStepSize must be finite and > 0, got %g.", h);
    if (!isfinite(t) || fabs(t - inst->time) > 1e-9 * fmax(1.0, fabs(inst->time)))
        return fail(inst,
                    "fmi3DoStep: currentCommunicationPoint %.17g differs from the FMU's time "
                    "%.17g.",
                    t, inst->time);
    if (inst->stop_time_defined && t + h > inst->stop_time + 1e-9 * fmax(1.0, fabs(inst->stop_time)))
        return fail(inst, "fmi3DoStep: step to t=%.17g goes beyond the stopTime %.17g.", t + h,
                    inst->stop_time);

    memcpy(x, inst->x, m->n_states * sizeof *x);
    plant_integrate(m, inst->real, x, h, (int)inst->integer[m->substeps]);
    for (size_t k = 0; k < m->n_states; ++k)
        if (!isfinite(x[k]))
            return fail(inst, "fmi3DoStep: state '%s' is not finite after the step from t=%.17g.",
                        m->variables[m->state_output[k]].name, t);

    memcpy(inst->x, x, m->n_states * sizeof *x);
    for (size_t k = 0; k < m->n_states; ++k) inst->real[m->state_output[k]] = x[k];
    inst->time = t + h;
    *lastSuccessfulTime = inst->time;
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* capabilities this FMU does not offer                                      */
/* ------------------------------------------------------------------------- */

WRAPPER_STUBS_BEGIN
UNSUPPORTED_FUNCTION_0(fmi3EnterEventMode, "hasEventMode=\"false\"")
UNSUPPORTED_FUNCTION_0(fmi3EnterStepMode, "no event mode: fmi3ExitInitializationMode enters step mode")
UNSUPPORTED_FUNCTION_0(fmi3EnterConfigurationMode, "no structural parameters")
UNSUPPORTED_FUNCTION_0(fmi3ExitConfigurationMode, "no structural parameters")
UNSUPPORTED_FUNCTION(fmi3GetClock, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     fmi3Clock values[])
UNSUPPORTED_FUNCTION(fmi3SetClock, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3Clock values[])
UNSUPPORTED_FUNCTION(fmi3GetIntervalDecimal, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
UNSUPPORTED_FUNCTION(fmi3GetIntervalFraction, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                     fmi3IntervalQualifier qualifiers[])
UNSUPPORTED_FUNCTION(fmi3GetShiftDecimal, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     fmi3Float64 shifts[])
UNSUPPORTED_FUNCTION(fmi3GetShiftFraction, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     fmi3UInt64 counters[], fmi3UInt64 resolutions[])
UNSUPPORTED_FUNCTION(fmi3SetIntervalDecimal, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3Float64 intervals[])
UNSUPPORTED_FUNCTION(fmi3SetIntervalFraction, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
UNSUPPORTED_FUNCTION(fmi3SetShiftDecimal, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3Float64 shifts[])
UNSUPPORTED_FUNCTION(fmi3SetShiftFraction, "no clocks",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
UNSUPPORTED_FUNCTION_0(fmi3EvaluateDiscreteStates, "providesEvaluateDiscreteStates=\"false\"")
UNSUPPORTED_FUNCTION(fmi3UpdateDiscreteStates, "hasEventMode=\"false\"",
                     fmi3Boolean *discreteStatesNeedUpdate, fmi3Boolean *terminateSimulation,
                     fmi3Boolean *nominalsOfContinuousStatesChanged,
                     fmi3Boolean *valuesOfContinuousStatesChanged,
                     fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
UNSUPPORTED_FUNCTION(fmi3GetNumberOfVariableDependencies, "providesPerElementDependencies=\"false\"",
                     fmi3ValueReference valueReference, size_t *nDependencies)
UNSUPPORTED_FUNCTION(fmi3GetVariableDependencies, "providesPerElementDependencies=\"false\"",
                     fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                     fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                     fmi3DependencyKind dependencyKinds[], size_t nDependencies)
UNSUPPORTED_FUNCTION(fmi3GetFMUState, "canGetAndSetFMUState=\"false\"",
                     fmi3FMUState *FMUState)
UNSUPPORTED_FUNCTION(fmi3SetFMUState, "canGetAndSetFMUState=\"false\"",
                     fmi3FMUState FMUState)
UNSUPPORTED_FUNCTION(fmi3FreeFMUState, "canGetAndSetFMUState=\"false\"",
                     fmi3FMUState *FMUState)
UNSUPPORTED_FUNCTION(fmi3SerializedFMUStateSize, "canSerializeFMUState=\"false\"",
                     fmi3FMUState FMUState, size_t *size)
UNSUPPORTED_FUNCTION(fmi3SerializeFMUState, "canSerializeFMUState=\"false\"",
                     fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
UNSUPPORTED_FUNCTION(fmi3DeserializeFMUState, "canSerializeFMUState=\"false\"",
                     const fmi3Byte serializedState[], size_t size, fmi3FMUState *FMUState)
UNSUPPORTED_FUNCTION(fmi3GetDirectionalDerivative, "providesDirectionalDerivatives=\"false\"",
                     const fmi3ValueReference unknowns[], size_t nUnknowns,
                     const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                     size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
UNSUPPORTED_FUNCTION(fmi3GetAdjointDerivative, "providesAdjointDerivatives=\"false\"",
                     const fmi3ValueReference unknowns[], size_t nUnknowns,
                     const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                     size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
UNSUPPORTED_FUNCTION(fmi3GetOutputDerivatives, "maxOutputDerivativeOrder=\"0\"",
                     const fmi3ValueReference valueReferences[], size_t nValueReferences,
                     const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
UNSUPPORTED_FUNCTION(fmi3ActivateModelPartition, "no Scheduled Execution",
                     fmi3ValueReference clockReference, fmi3Float64 activationTime)
/* Model Exchange functions: this FMU is Co-Simulation only. */
UNSUPPORTED_FUNCTION_0(fmi3EnterContinuousTimeMode, "Co-Simulation only")
UNSUPPORTED_FUNCTION(fmi3CompletedIntegratorStep, "Co-Simulation only",
                     fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *enterEventMode,
                     fmi3Boolean *terminateSimulation)
UNSUPPORTED_FUNCTION(fmi3SetTime, "Co-Simulation only",
                     fmi3Float64 time)
UNSUPPORTED_FUNCTION(fmi3SetContinuousStates, "Co-Simulation only",
                     const fmi3Float64 continuousStates[], size_t nContinuousStates)
UNSUPPORTED_FUNCTION(fmi3GetContinuousStateDerivatives, "Co-Simulation only",
                     fmi3Float64 derivatives[], size_t nContinuousStates)
UNSUPPORTED_FUNCTION(fmi3GetEventIndicators, "Co-Simulation only",
                     fmi3Float64 eventIndicators[], size_t nEventIndicators)
UNSUPPORTED_FUNCTION(fmi3GetContinuousStates, "Co-Simulation only",
                     fmi3Float64 continuousStates[], size_t nContinuousStates)
UNSUPPORTED_FUNCTION(fmi3GetNominalsOfContinuousStates, "Co-Simulation only",
                     fmi3Float64 nominals[], size_t nContinuousStates)
UNSUPPORTED_FUNCTION(fmi3GetNumberOfEventIndicators, "Co-Simulation only",
                     size_t *nEventIndicators)
UNSUPPORTED_FUNCTION(fmi3GetNumberOfContinuousStates, "Co-Simulation only",
                     size_t *nContinuousStates)
WRAPPER_STUBS_END
