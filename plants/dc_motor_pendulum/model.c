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
    /* name          type          causality        variability       start     min   max  open */
    {"J",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.91e-4,  0.0,  INF, 1},
    {"m",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.055,    0.0,  INF, 0},
    {"g",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.81,    -INF,  INF, 0},
    {"l",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.042,    0.0,  INF, 0},
    {"b",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3e-6,     0.0,  INF, 0},
    {"K",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.0536,  -INF,  INF, 0},
    {"R",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.5,      0.0,  INF, 1},
    {"u_max",       PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3.0,      0.0,  INF, 0},
    {"omega_max",   PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    15.0 * PI, 0.0, INF, 1},
    {"alpha0",      PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,     -PI,      -INF,  INF, 0},
    {"alpha_dot0",  PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,     -INF,  INF, 0},
    {"u",           PLANT_REAL,    PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0},
    {"alpha",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0},
    {"alpha_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -INF,  INF, 0},
    {"n_substeps",  PLANT_INTEGER, PLANT_PARAMETER, PLANT_FIXED,      1.0,      1.0,  1e6, 0},
};

static double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const double u = clamp(v[VR_U], -v[VR_U_MAX], v[VR_U_MAX]);
    const double K = v[VR_K], R = v[VR_R];
    (void)mode;
    dx[0] = x[1];
    dx[1] = (v[VR_M] * v[VR_G] * v[VR_L] * sin(x[0]) - v[VR_B] * x[1] - K * K / R * x[1] +
             K / R * u) /
            v[VR_J];
}

static void after_step(const double *v, double *x) {
    double a = fmod(x[0] + PI, 2.0 * PI); /* in (-2 pi, 2 pi) */
    if (a < 0.0) a += 2.0 * PI;
    a -= PI;
    if (a >= PI) a -= 2.0 * PI; /* rounding can land exactly on +pi */
    x[0] = a;
    x[1] = clamp(x[1], -v[VR_OMEGA_MAX], v[VR_OMEGA_MAX]);
}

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
