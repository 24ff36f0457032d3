/*
 * two_link_arm - a two-link planar manipulator moving in the horizontal plane (no gravity), two
 * joint torques as inputs: the two-link manipulator example of Busoniu, Babuska, De Schutter and
 * Ernst (2010), "Reinforcement Learning and Dynamic Programming Using Function Approximators", CRC
 * Press. The constants (docs/two_link_arm.md says which were confirmed against the book: none of
 * them could be, they are the project lead's recollection): l1 = l2 = 0.4 m, m1 = 1.25 kg,
 * m2 = 0.8 kg, I1 = 0.066 kg m^2, I2 = 0.043 kg m^2 (about the centres of mass), c1 = c2 = 0.2 m
 * (joint to centre of mass), b1 = 0.08, b2 = 0.02 kg/s (viscous joint damping), |tau1| <= 1.5 N m,
 * |tau2| <= 1 N m, joint velocities bounded to [-2 pi, 2 pi] rad/s, Ts = 0.05 s.
 *
 * The standard rigid two-link dynamics, alpha = (alpha1, alpha2), alpha2 relative to link 1:
 *
 *   M(alpha) alpha'' + C(alpha, alpha') alpha' = tau,
 *   M = [P1 + P2 + 2 P3 cos(alpha2),  P2 + P3 cos(alpha2);  P2 + P3 cos(alpha2),  P2],
 *   C = [b1 - P3 alpha2' sin(alpha2),  -P3 (alpha1' + alpha2') sin(alpha2);  P3 alpha1' sin(alpha2),  b2],
 *   P1 = m1 c1^2 + m2 l1^2 + I1,  P2 = m2 c2^2 + I2,  P3 = m2 l1 c2,
 *
 * (the damping diag(b1, b2) folded into C, as the book writes it). The torques are saturated to
 * their bounds. After every communication step both angles are wrapped into [-pi, pi) and both
 * velocities clipped to [-omega_max, omega_max]. Internal state order (and the reward's x):
 * (alpha1, alpha1_dot, alpha2, alpha2_dot).
 * The variable table below must match modelDescription.xml (index = value reference).
 *
 * Included by plants/two_link_arm/model.c (the shipped co-simulation FMU) and by the test FMUs of
 * other export styles, which define before including it:
 *   ARM_MODEL_IDENTIFIER, ARM_GUID  the FMU's modelIdentifier and guid (required)
 *   ARM_MODEL_EXCHANGE 1            for fmi2_me.c: n_substeps replaced by the Real parameter
 *                                   sample_period (the period of the time events at which the
 *                                   angles are wrapped and the velocities clipped,
 *                                   plant_model_me.h), and the derivatives der(...) as locals
 */
#ifndef LSPI_ARM_MODEL_H
#define LSPI_ARM_MODEL_H

#include <math.h>

#include "plant_model.h"

#if !defined(ARM_MODEL_IDENTIFIER) || !defined(ARM_GUID)
#error "define ARM_MODEL_IDENTIFIER and ARM_GUID before including arm_model.h"
#endif
#ifndef ARM_MODEL_EXCHANGE
#define ARM_MODEL_EXCHANGE 0
#endif
#if ARM_MODEL_EXCHANGE
#include "plant_model_me.h"
#endif

enum {
    VR_L1,
    VR_L2,
    VR_M1,
    VR_M2,
    VR_I1,
    VR_I2,
    VR_C1,
    VR_C2,
    VR_B1,
    VR_B2,
    VR_TAU1_MAX,
    VR_TAU2_MAX,
    VR_OMEGA_MAX,
    VR_ALPHA1_0,
    VR_ALPHA1_DOT0,
    VR_ALPHA2_0,
    VR_ALPHA2_DOT0,
    VR_TAU1,
    VR_TAU2,
    VR_ALPHA1,
    VR_ALPHA1_DOT,
    VR_ALPHA2,
    VR_ALPHA2_DOT,
#if ARM_MODEL_EXCHANGE
    VR_SAMPLE_PERIOD,
    VR_DER_ALPHA1,
    VR_DER_ALPHA1_DOT,
    VR_DER_ALPHA2,
    VR_DER_ALPHA2_DOT,
#else
    VR_N_SUBSTEPS,
#endif
    N_VARIABLES
};

#define PI 3.14159265358979323846
#define INF HUGE_VAL

static const PlantVariable variables[N_VARIABLES] = {
    /* name           type          causality        variability       start   min   max  open settable start */
    {"l1",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.4,    0.0,  INF, 1, 0},
    {"l2",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.4,    0.0,  INF, 1, 0},
    {"m1",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.25,   0.0,  INF, 0, 0},
    {"m2",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.8,    0.0,  INF, 0, 0},
    {"I1",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.066,  0.0,  INF, 0, 0},
    {"I2",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.043,  0.0,  INF, 1, 0},
    {"c1",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.2,    0.0,  INF, 0, 0},
    {"c2",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.2,    0.0,  INF, 0, 0},
    {"b1",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.08,   0.0,  INF, 0, 0},
    {"b2",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.02,   0.0,  INF, 0, 0},
    {"tau1_max",     PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.5,    0.0,  INF, 0, 0},
    {"tau2_max",     PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.0,    0.0,  INF, 0, 0},
    {"omega_max",    PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    2.0 * PI, 0.0, INF, 1, 0},
    {"alpha1_0",     PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,   -INF,  INF, 0, 0},
    {"alpha1_dot0",  PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,   -INF,  INF, 0, 0},
    {"alpha2_0",     PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,   -INF,  INF, 0, 0},
    {"alpha2_dot0",  PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,   -INF,  INF, 0, 0},
    {"tau1",         PLANT_REAL,    PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"tau2",         PLANT_REAL,    PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"alpha1",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"alpha1_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"alpha2",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"alpha2_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
#if ARM_MODEL_EXCHANGE
    {"sample_period", PLANT_REAL,   PLANT_PARAMETER, PLANT_FIXED,      0.05,   0.0,  INF, 0, 0},
    {"der(alpha1)",  PLANT_REAL,    PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"der(alpha1_dot)", PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"der(alpha2)",  PLANT_REAL,    PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
    {"der(alpha2_dot)", PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,   -INF,  INF, 0, 0},
#else
    {"n_substeps",   PLANT_INTEGER, PLANT_PARAMETER, PLANT_FIXED,      10.0,   1.0,  1e6, 0, 0},
#endif
};

static double saturate(double u, double bound) { return u < -bound ? -bound : (u > bound ? bound : u); }

/* x = (alpha1, alpha1', alpha2, alpha2'); alpha'' = M^-1 (tau - C alpha'). l2 does not enter the
 * dynamics (only c2 and I2 describe link 2's mass); it is a parameter for the arm's geometry. */
static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const double m2 = v[VR_M2], l1 = v[VR_L1], c1 = v[VR_C1], c2 = v[VR_C2];
    const double p1 = v[VR_M1] * c1 * c1 + m2 * l1 * l1 + v[VR_I1];
    const double p2 = m2 * c2 * c2 + v[VR_I2];
    const double p3 = m2 * l1 * c2;
    const double w1 = x[1], w2 = x[3];
    const double c = cos(x[2]), s = sin(x[2]);
    const double m11 = p1 + p2 + 2.0 * p3 * c, m12 = p2 + p3 * c, m22 = p2;
    /* tau - C alpha' */
    const double r1 = saturate(v[VR_TAU1], v[VR_TAU1_MAX]) - (v[VR_B1] - p3 * w2 * s) * w1 + p3 * (w1 + w2) * s * w2;
    const double r2 = saturate(v[VR_TAU2], v[VR_TAU2_MAX]) - p3 * w1 * s * w1 - v[VR_B2] * w2;
    const double det = m11 * m22 - m12 * m12; /* > 0: M is positive definite */
    (void)mode;
    dx[0] = w1;
    dx[1] = (m22 * r1 - m12 * r2) / det;
    dx[2] = w2;
    dx[3] = (m11 * r2 - m12 * r1) / det;
}

/* An angle wrapped into [-pi, pi), as the pendulum's (pendulum_equations.h). */
static double wrap(double a) {
    double w = fmod(a + PI, 2.0 * PI); /* in (-2 pi, 2 pi) */
    if (w < 0.0) w += 2.0 * PI;
    w -= PI;
    if (w >= PI) w -= 2.0 * PI; /* rounding can land exactly on +pi */
    return w;
}

static void after_step(const double *v, double *x) {
    const double w = v[VR_OMEGA_MAX];
    x[0] = wrap(x[0]);
    x[1] = saturate(x[1], w);
    x[2] = wrap(x[2]);
    x[3] = saturate(x[3], w);
}

const PlantModel plant_model = {
    ARM_MODEL_IDENTIFIER,
    ARM_GUID,
    N_VARIABLES,
    variables,
    4,
    {VR_ALPHA1, VR_ALPHA1_DOT, VR_ALPHA2, VR_ALPHA2_DOT},
    {VR_ALPHA1_0, VR_ALPHA1_DOT0, VR_ALPHA2_0, VR_ALPHA2_DOT0},
#if ARM_MODEL_EXCHANGE
    PLANT_NO_VARIABLE, /* no sub-step count: the importer integrates */
#else
    VR_N_SUBSTEPS,
#endif
    NULL,
    derivatives,
    after_step,
};

#if ARM_MODEL_EXCHANGE
const PlantModelExchange plant_model_exchange = {
    {VR_DER_ALPHA1, VR_DER_ALPHA1_DOT, VR_DER_ALPHA2, VR_DER_ALPHA2_DOT},
    VR_SAMPLE_PERIOD,
};
#endif

#endif /* LSPI_ARM_MODEL_H */
