/*
 * fake_fmu3.c - a tiny FMI 3.0 co-simulation FMU for tests/cpp/test_fmi3_host.cpp (and, through
 * fmpy, tests/python/test_fmi3.py): the outcomes
 * of fmi3DoStep that the pendulum never produces, and which calls the host makes after them.
 *
 * Model: Float64 input u (vr 0), Float64 output x (vr 1) with x' = u (the integer and Boolean
 * setters write u too, for a model description that declares u of such a type), the fixed parameter x0
 * (vr 2) that sets x at fmi3ExitInitializationMode, and the tunable parameter outcome (vr 3) that
 * chooses what fmi3DoStep does: 0 a normal step, 1 a step that sets terminateSimulation, 2 one that
 * returns early (earlyReturn, half the step done), 3 fmi3Error, 4 fmi3Fatal. The test reads how
 * often fmi3Terminate and fmi3FreeInstance were called, and how many calls came after fmi3Fatal,
 * through lspi_fake_fmu3_calls (found with dlsym in the library the host loaded).
 *
 * The FMI 3.0 types are declared here, as in cpp/src/fmi3_host.cpp, so that no headers are needed.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(void *env, fmi3Status status, const char *category, const char *message);

#define EXPORT __attribute__((visibility("default")))

static int terminates, frees, after_fatal, fatal;

EXPORT int lspi_fake_fmu3_calls(const char *name) {
    if (strcmp(name, "fmi3Terminate") == 0) return terminates;
    if (strcmp(name, "fmi3FreeInstance") == 0) return frees;
    if (strcmp(name, "after fatal") == 0) return after_fatal;
    return -1;
}

#define COUNT() \
    if (fatal) ++after_fatal

typedef struct {
    void *env;
    fmi3LogMessageCallback log;
    double time, v[4]; /* u, x, x0, outcome */
} Instance;

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT void *fmi3InstantiateCoSimulation(const char *name, const char *token, const char *resources, bool visible,
                                         bool logging_on, bool event_mode_used, bool early_return_allowed,
                                         const uint32_t required[], size_t n_required, void *env,
                                         fmi3LogMessageCallback log, void *update) {
    Instance *inst;
    (void)name, (void)token, (void)resources, (void)visible, (void)logging_on, (void)required, (void)update;
    if (event_mode_used || early_return_allowed || n_required > 0) return NULL; /* the host asks for none */
    inst = (Instance *)calloc(1, sizeof *inst);
    if (inst != NULL) {
        inst->env = env;
        inst->log = log;
    }
    return inst;
}

EXPORT void fmi3FreeInstance(void *instance) {
    COUNT();
    ++frees;
    free(instance);
}

EXPORT fmi3Status fmi3EnterInitializationMode(void *instance, bool tolerance_defined, double tolerance,
                                              double start, bool stop_defined, double stop) {
    (void)tolerance_defined, (void)tolerance, (void)stop_defined, (void)stop;
    COUNT();
    ((Instance *)instance)->time = start;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(void *instance) {
    Instance *inst = (Instance *)instance;
    COUNT();
    inst->v[1] = inst->v[2];
    return fmi3OK;
}

EXPORT fmi3Status fmi3Terminate(void *instance) {
    (void)instance;
    COUNT();
    ++terminates;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Reset(void *instance) {
    Instance *inst = (Instance *)instance;
    COUNT();
    memset(inst->v, 0, sizeof inst->v);
    inst->time = 0.0;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(void *instance, const uint32_t vr[], size_t nvr, const double values[],
                                 size_t n_values) {
    Instance *inst = (Instance *)instance;
    COUNT();
    if (n_values != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] > 3) return fmi3Error;
        inst->v[vr[i]] = values[i];
    }
    return fmi3OK;
}

/* The integer and Boolean setters store the value as a double into the same variables, so that an
 * input u (vr 0) declared Int8 ... UInt64 or Boolean drives x' = u: the test reads back through x
 * which value, converted how, reached the FMU. */
#define SETTER(name, type)                                                                        \
    EXPORT fmi3Status name(void *instance, const uint32_t vr[], size_t nvr, const type values[],  \
                           size_t n_values) {                                                     \
        Instance *inst = (Instance *)instance;                                                    \
        COUNT();                                                                                  \
        if (n_values != nvr) return fmi3Error;                                                    \
        for (size_t i = 0; i < nvr; ++i) {                                                        \
            if (vr[i] > 3) return fmi3Error;                                                      \
            inst->v[vr[i]] = (double)values[i];                                                   \
        }                                                                                         \
        return fmi3OK;                                                                            \
    }
SETTER(fmi3SetInt8, int8_t)
SETTER(fmi3SetUInt8, uint8_t)
SETTER(fmi3SetInt16, int16_t)
SETTER(fmi3SetUInt16, uint16_t)
SETTER(fmi3SetInt32, int32_t)
SETTER(fmi3SetUInt32, uint32_t)
SETTER(fmi3SetInt64, int64_t)
SETTER(fmi3SetUInt64, uint64_t)
SETTER(fmi3SetBoolean, bool)

EXPORT fmi3Status fmi3GetFloat64(void *instance, const uint32_t vr[], size_t nvr, double values[], size_t n_values) {
    Instance *inst = (Instance *)instance;
    COUNT();
    if (n_values != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] > 3) return fmi3Error;
        values[i] = inst->v[vr[i]];
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3DoStep(void *instance, double t, double h, bool no_set_prior, bool *event_handling_needed,
                             bool *terminate_simulation, bool *early_return, double *last_successful_time) {
    Instance *inst = (Instance *)instance;
    const int outcome = (int)inst->v[3];
    (void)no_set_prior;
    COUNT();
    *event_handling_needed = false;
    *terminate_simulation = outcome == 1;
    *early_return = outcome == 2;
    if (outcome == 2) h *= 0.5;
    if (outcome >= 3) {
        if (inst->log) inst->log(inst->env, fmi3Error, "logStatusError", "fake: the step fails as asked");
        if (outcome == 4) fatal = 1;
        return outcome == 3 ? fmi3Error : fmi3Fatal;
    }
    inst->v[1] += h * inst->v[0];
    inst->time = t + h;
    *last_successful_time = inst->time;
    return fmi3OK;
}

/* The rest of the FMI 3.0 API, exported only because an importer may resolve every function when
 * it loads the library (fmpy does); never called by the hosts, they fail if they are. */
#define STUB(name) \
    EXPORT int name(void) { return fmi3Error; }
STUB(fmi3SetDebugLogging)
STUB(fmi3InstantiateModelExchange)
STUB(fmi3InstantiateScheduledExecution)
STUB(fmi3EnterEventMode)
STUB(fmi3GetFloat32)
STUB(fmi3GetInt8)
STUB(fmi3GetUInt8)
STUB(fmi3GetInt16)
STUB(fmi3GetUInt16)
STUB(fmi3GetInt32)
STUB(fmi3GetUInt32)
STUB(fmi3GetInt64)
STUB(fmi3GetUInt64)
STUB(fmi3GetBoolean)
STUB(fmi3GetString)
STUB(fmi3GetBinary)
STUB(fmi3GetClock)
STUB(fmi3SetFloat32)
STUB(fmi3SetString)
STUB(fmi3SetBinary)
STUB(fmi3SetClock)
STUB(fmi3GetNumberOfVariableDependencies)
STUB(fmi3GetVariableDependencies)
STUB(fmi3GetFMUState)
STUB(fmi3SetFMUState)
STUB(fmi3FreeFMUState)
STUB(fmi3SerializedFMUStateSize)
STUB(fmi3SerializeFMUState)
STUB(fmi3DeserializeFMUState)
STUB(fmi3GetDirectionalDerivative)
STUB(fmi3GetAdjointDerivative)
STUB(fmi3EnterConfigurationMode)
STUB(fmi3ExitConfigurationMode)
STUB(fmi3GetIntervalDecimal)
STUB(fmi3GetIntervalFraction)
STUB(fmi3GetShiftDecimal)
STUB(fmi3GetShiftFraction)
STUB(fmi3SetIntervalDecimal)
STUB(fmi3SetIntervalFraction)
STUB(fmi3SetShiftDecimal)
STUB(fmi3SetShiftFraction)
STUB(fmi3EvaluateDiscreteStates)
STUB(fmi3UpdateDiscreteStates)
STUB(fmi3EnterContinuousTimeMode)
STUB(fmi3CompletedIntegratorStep)
STUB(fmi3SetTime)
STUB(fmi3SetContinuousStates)
STUB(fmi3GetContinuousStateDerivatives)
STUB(fmi3GetEventIndicators)
STUB(fmi3GetContinuousStates)
STUB(fmi3GetNominalsOfContinuousStates)
STUB(fmi3GetNumberOfEventIndicators)
STUB(fmi3GetNumberOfContinuousStates)
STUB(fmi3EnterStepMode)
STUB(fmi3GetOutputDerivatives)
STUB(fmi3ActivateModelPartition)
