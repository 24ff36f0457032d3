/*
 * ramp_me - test FMU (issue 12): a switching model with a known event time, as an FMI 2.0 Model
 * Exchange FMU (plants/common/fmi2_me.c). One state x, x' = u below x_switch and x' = gain * u at
 * or above it: the region is the model's mode, a discrete state with one event indicator (see
 * fmi2_me.c). With a constant input the solution is piecewise linear, which RK4 integrates
 * exactly, so an importer's result is checked against x(t) itself; with x_switch = 1, u = 1 and a
 * 0.25 s sampling period from x = 0 the switch falls exactly on a communication point (t = 1).
 */
#include <math.h>

#include "plant_model.h"
#include "plant_model_me.h"

enum { VR_X_SWITCH, VR_GAIN, VR_U, VR_X, VR_DER_X, N_VARIABLES };

#define INF HUGE_VAL

static const PlantVariable variables[N_VARIABLES] = {
    /* name       type        causality        variability       start  min   max  open settable start */
    {"x_switch", PLANT_REAL, PLANT_PARAMETER, PLANT_TUNABLE,    1.0,  -INF,  INF, 0, 0},
    {"gain",     PLANT_REAL, PLANT_PARAMETER, PLANT_TUNABLE,    2.0,  -INF,  INF, 0, 0},
    {"u",        PLANT_REAL, PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,  -INF,  INF, 0, 0},
    {"x",        PLANT_REAL, PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,  -INF,  INF, 0, 1},
    {"der(x)",   PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,  -INF,  INF, 0, 0},
};

/* The region x >= x_switch is closed: a state exactly on the switch is in the upper one. */
static int mode(const double *v, const double *x) { return x[0] >= v[VR_X_SWITCH] ? 1 : 0; }

static void derivatives(const double *v, const double *x, int region, double *dx) {
    (void)x;
    dx[0] = region ? v[VR_GAIN] * v[VR_U] : v[VR_U];
}

const PlantModel plant_model = {
    "ramp_me",
    "{7d1c0b52-5a3e-4f8e-9b61-2c4e8a0f9d17}",
    N_VARIABLES,
    variables,
    1,
    {VR_X},
    {VR_X}, /* the initial state: the state's own start value */
    PLANT_NO_VARIABLE, /* no sub-step count: the importer integrates */
    mode,
    derivatives,
    NULL, /* no after_step, hence no time events */
};

const PlantModelExchange plant_model_exchange = {
    {VR_DER_X},
    PLANT_NO_VARIABLE,
};
