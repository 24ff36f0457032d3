/*
 * pendulum_stiff_me - test FMU (issue 12): the DC-motor pendulum of plants/dc_motor_pendulum with
 * its armature inductance L kept, as an FMI 2.0 Model Exchange FMU (built with
 * plants/common/fmi2_me.c). The paper's model (eq. (36)) drops L: the motor current is then
 * i = (u - K alpha') / R at once. Kept, the current is a third state with the electrical time
 * constant L / R (1.05e-4 s at L = 1 mH, R = 9.5 Ohm), 48 times shorter than the 5 ms sampling
 * period: a stiff model. An explicit RK4 with h = 5 ms diverges on it (its stability interval on
 * the negative real axis ends at h lambda = -2.785, here h R / L = 47.5); an implicit BDF (CVODE) is
 * stable at any step.
 *
 *   alpha''  = (m g l sin(alpha) - b alpha' + K i) / J
 *   L i'     = u - R i - K alpha',   u saturated to [-u_max, u_max]
 *
 * As L -> 0 it tends to the paper's pendulum (the tests compare the two). alpha is wrapped and
 * alpha' clipped at time events every sample_period, as in pendulum_me.
 */
#include <math.h>

#include "pendulum_equations.h"
#include "pendulum_parameters.h" /* the shipped pendulum's rows of J ... R, u_max, omega_max */
#include "plant_model.h"
#include "plant_model_me.h"

enum {
    PENDULUM_PHYSICAL_VRS,
    VR_INDUCTANCE,
    PENDULUM_LIMIT_VRS,
    VR_SAMPLE_PERIOD,
    VR_U,
    VR_ALPHA,
    VR_ALPHA_DOT,
    VR_CURRENT,
    VR_DER_ALPHA,
    VR_DER_ALPHA_DOT,
    VR_DER_CURRENT,
    N_VARIABLES
};

#define INF HUGE_VAL

static const PlantVariable variables[N_VARIABLES] = {
    /* name             type        causality        variability       start     min   max  open settable start */
    PENDULUM_PHYSICAL_ROWS,
    {"L",               PLANT_REAL, PLANT_PARAMETER, PLANT_TUNABLE,    1e-3,     0.0,  INF, 1, 0},
    PENDULUM_LIMIT_ROWS,
    {"sample_period",   PLANT_REAL, PLANT_PARAMETER, PLANT_FIXED,      0.005,    0.0,  INF, 0, 0},
    {"u",               PLANT_REAL, PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"alpha",           PLANT_REAL, PLANT_OUTPUT,    PLANT_CONTINUOUS, -PENDULUM_PI, -INF, INF, 0, 1},
    {"alpha_dot",       PLANT_REAL, PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 1},
    {"i",               PLANT_REAL, PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 1},
    {"der(alpha)",      PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"der(alpha_dot)",  PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"der(i)",          PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
};

static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const double u = pendulum_clamp(v[VR_U], -v[VR_U_MAX], v[VR_U_MAX]);
    (void)mode;
    (void)pendulum_derivatives; /* the paper's L = 0 form of these equations, not used here */
    dx[0] = x[1];
    dx[1] = (v[VR_M] * v[VR_G] * v[VR_L] * sin(x[0]) - v[VR_B] * x[1] + v[VR_K] * x[2]) / v[VR_J];
    dx[2] = (u - v[VR_R] * x[2] - v[VR_K] * x[1]) / v[VR_INDUCTANCE];
}

static void after_step(const double *v, double *x) { pendulum_after_step(v[VR_OMEGA_MAX], x); }

const PlantModel plant_model = {
    "pendulum_stiff_me",
    "{5d0f7a31-8c2b-4e69-b1d4-2a9e6c7f3b58}",
    N_VARIABLES,
    variables,
    3,
    {VR_ALPHA, VR_ALPHA_DOT, VR_CURRENT},
    {VR_ALPHA, VR_ALPHA_DOT, VR_CURRENT}, /* the initial state: the states' own start values */
    PLANT_NO_VARIABLE,                    /* no sub-step count: the importer integrates */
    NULL,
    derivatives,
    after_step,
};

const PlantModelExchange plant_model_exchange = {
    {VR_DER_ALPHA, VR_DER_ALPHA_DOT, VR_DER_CURRENT},
    VR_SAMPLE_PERIOD,
};
