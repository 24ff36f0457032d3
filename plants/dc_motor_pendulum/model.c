/*
 * dc_motor_pendulum - a pole on a DC motor (Busoniu et al. 2010, ApproxRL "ipsetup";
 * paper section 4.2, eq. (36)).
 *
 *   alpha'' = (m g l sin(alpha) - b alpha' - K^2/R alpha' + K/R u) / J,   alpha = 0 upright,
 *
 * with the input voltage u saturated to [-u_max, u_max]. After every communication step the
 * angle is wrapped into [-pi, pi) and the angular velocity clipped to [-omega_max, omega_max].
 * The variable table below must match modelDescription.xml (index = value reference).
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
    VR_ALPHA0,
    VR_ALPHA_DOT0,
    VR_U,
    VR_ALPHA,
    VR_ALPHA_DOT,
    VR_N_SUBSTEPS,
    N_VARIABLES
};

#define PI 3.14159265358979323846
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
    {"omega_max",   PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    15.0 * PI, 0.0, INF, 1, 0},
    {"alpha0",      PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,     -PI,      -INF,  INF, 0, 0},
    {"alpha_dot0",  PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,     -INF,  INF, 0, 0},
    {"u",           PLANT_REAL,    PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"alpha",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"alpha_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0, 0},
    {"n_substeps",  PLANT_INTEGER, PLANT_PARAMETER, PLANT_FIXED,      1.0,      1.0,  1e6, 0, 0},
};

static PendulumParameters parameters(const double *v) {
    const PendulumParameters p = {v[VR_J], v[VR_M], v[VR_G], v[VR_L], v[VR_B],
                                  v[VR_K], v[VR_R], v[VR_U_MAX], v[VR_OMEGA_MAX]};
    return p;
}

static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const PendulumParameters p = parameters(v);
    (void)mode;
    pendulum_derivatives(&p, v[VR_U], x, dx);
}

static void after_step(const double *v, double *x) { pendulum_after_step(v[VR_OMEGA_MAX], x); }

const PlantModel plant_model = {
    "dc_motor_pendulum",
    "{fed37b9e-1846-40d1-bd1f-3bf33887a316}",
    N_VARIABLES,
    variables,
    2,
    {VR_ALPHA, VR_ALPHA_DOT},
    {VR_ALPHA0, VR_ALPHA_DOT0},
    VR_N_SUBSTEPS,
    NULL,
    derivatives,
    after_step,
};
