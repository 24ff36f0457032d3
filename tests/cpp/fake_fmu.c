/*
 * fake_fmu.c - a tiny FMI 2.0 co-simulation FMU for tests/cpp/test_fmi_host.cpp, which checks
 * which FMI functions the native host calls, and when.
 *
 * Model: one Real input u (vr 0), one Real output x (vr 1) with x' = u, the fixed parameter x0
 * (vr 2) that sets x at fmi2ExitInitializationMode, and the tunable parameter step_status (vr 3):
 * fmi2DoStep returns (fmi2Status) step_status, so the test can make a step fail with fmi2Error or
 * fmi2Fatal. Every exported FMI function counts its calls, and calls made after the FMU returned
 * fmi2Fatal are counted apart; the test reads the counts through lspi_fake_fmu_calls (found with
 * dlsym in the same loaded library as the host's).
 *
 * The FMI types are declared here, as in cpp/src/fmi_host.cpp, so that no FMI headers are needed.
 */
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

static const char *const kFunctions[] = {
    "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment",
    "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2SetReal", "fmi2GetReal", "fmi2DoStep"};
enum { N_FUNCTIONS = sizeof kFunctions / sizeof kFunctions[0] };
static int calls[N_FUNCTIONS];
static int calls_after_fatal; /* FMI 2.0: after fmi2Fatal no function may be called */
static int fatal;             /* some call returned fmi2Fatal (it concerns every instance) */

static void count(int function) {
    ++calls[function];
    if (fatal) ++calls_after_fatal;
}

/* How often the named FMI function was called, or with "after fatal" how many FMI calls came
 * after a call returned fmi2Fatal; -1 for an unknown name. */
EXPORT int lspi_fake_fmu_calls(const char *name) {
    if (strcmp(name, "after fatal") == 0) return calls_after_fatal;
    for (int i = 0; i < N_FUNCTIONS; ++i)
        if (strcmp(name, kFunctions[i]) == 0) return calls[i];
    return -1;
}

typedef struct {
    fmi2CallbackFunctions callbacks;
    double time, u, x, x0, step_status;
} Instance;

EXPORT const char *fmi2GetVersion(void) {
    count(0);
    return "2.0";
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *callbacks,
                                     fmi2Boolean visible, fmi2Boolean logging_on) {
    Instance *inst;
    (void)name, (void)guid, (void)resources, (void)visible, (void)logging_on;
    count(1);
    if (type != fmi2CoSimulation || callbacks == NULL) return NULL;
    inst = calloc(1, sizeof *inst);
    if (inst != NULL) inst->callbacks = *callbacks;
    return inst;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    count(2);
    free(c);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                                      fmi2Real tolerance, fmi2Real start, fmi2Boolean stop_defined,
                                      fmi2Real stop) {
    (void)tolerance_defined, (void)tolerance, (void)stop_defined, (void)stop;
    count(3);
    ((Instance *)c)->time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    (void)c;
    count(4);
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = c;
    count(5);
    inst->x = inst->x0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    (void)c;
    count(6);
    return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = c;
    count(7);
    inst->time = inst->u = inst->x = inst->x0 = inst->step_status = 0.0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real value[]) {
    Instance *inst = c;
    count(8);
    for (size_t i = 0; i < n; ++i) {
        switch (vr[i]) {
        case 0: inst->u = value[i]; break;
        case 2: inst->x0 = value[i]; break;
        case 3: inst->step_status = value[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real value[]) {
    Instance *inst = c;
    count(9);
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != 1) return fmi2Error;
        value[i] = inst->x;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Instance *inst = c;
    const fmi2Status status = (fmi2Status)(int)inst->step_status;
    (void)t, (void)no_prior;
    count(10);
    if (status == fmi2OK) {
        inst->x += h * inst->u;
        inst->time += h;
        return fmi2OK;
    }
    if (status == fmi2Fatal) fatal = 1;
    inst->callbacks.logger(inst->callbacks.componentEnvironment, "fake", status, "logStatusError",
                           "fmi2DoStep: failing on purpose with status %d", (int)status);
    return status;
}
