/*
 * pendulum_free - test FMU (issue 12): the DC-motor pendulum without an input (an autonomous plant,
 * the motor voltage 0), states set through their start values as in pendulum_start_values. The
 * equations are the shipped plant's (pendulum_equations.h): its trajectories are those of the
 * shipped pendulum with u = 0, bit for bit.
 */
#include <math.h>

#include "pendulum_equations.h"
#include "plant_model.h"

enum {
    VR_J,
    VR_M,
    VR_G,
    VR_L,
    VR_B,
    VR_K,
    VR_R,
    VR_U_MAX,
    VR_OMEGA_MAX,
    VR_ALPHA,
    VR_ALPHA_DOT,
    VR_N_SUBSTEPS,
    N_VARIABLES
};

#define INF HUGE_VAL

static const PlantVariable variables[N_VARIABLES] = {
    /* name          type          causality        variability       start     min   max  open settable start */
    {"J",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.91e-4,  0.0,  INF, 1, 0},
    {"m",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.055,    0.0,  INF, 0, 0},
    {"g",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.81,    -INF,  INF, 0, 0},
    {"l",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.042,    0.0,  INF, 0, 0},
    {"b",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3e-6,     0.0,  INF, 0, 0},
    {"K",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.0536,  -INF,  INF, 0, 0},
    {"R",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.5,      0.0,  INF, 1, 0},
    {"u_max",       PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3.0,      0.0,  INF, 0, 0},
    {"omega_max",   PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    15.0 * PENDULUM_PI, 0.0, INF, 1, 0},
    {"alpha",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, -PENDULUM_PI, -INF, INF, 0, 1},
    {"alpha_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 1},
    {"n_substeps",  PLANT_INTEGER, PLANT_PARAMETER, PLANT_FIXED,      1.0,      1.0,  1e6, 0, 0},
};

static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const PendulumParameters p = {v[VR_J], v[VR_M], v[VR_G], v[VR_L], v[VR_B],
                                  v[VR_K], v[VR_R], v[VR_U_MAX], v[VR_OMEGA_MAX]};
    (void)mode;
    pendulum_derivatives(&p, 0.0, x, dx);
}

static void after_step(const double *v, double *x) { pendulum_after_step(v[VR_OMEGA_MAX], x); }

const PlantModel plant_model = {
    "pendulum_free",
    "{9b0d2e17-4c3a-4f85-b1e6-7a2c5d8f3e90}",
    N_VARIABLES,
    variables,
    2,
    {VR_ALPHA, VR_ALPHA_DOT},
    {VR_ALPHA, VR_ALPHA_DOT}, /* the initial state: the outputs' own start values */
    VR_N_SUBSTEPS,
    NULL,
    derivatives,
    after_step,
};
