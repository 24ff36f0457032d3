/*
 * pendulum_model.h - the DC-motor pendulum's PlantModel (variable table, equations, states), shared
 * by the shipped plant (model.c here) and the test FMUs that package the same plant in other export
 * styles (tests/fmus/pendulum_*), so that one table serves them all and every style computes the
 * same trajectory bit for bit. The value references are the table's indices; each style's
 * modelDescription.xml must list them in this order.
 *
 * The including model.c defines, before the #include:
 *   PENDULUM_MODEL_IDENTIFIER, PENDULUM_GUID   the modelIdentifier and guid of its model description;
 * and, where it differs from the shipped plant's style:
 *   PENDULUM_START_PARAMETERS 0    the initial state is the start values of the outputs alpha,
 *                                  alpha_dot (initial="exact"), not the parameters alpha0,
 *                                  alpha_dot0 (default 1, the shipped plant);
 *   PENDULUM_HAS_INPUT 0           no input (an autonomous plant, u = 0; default 1);
 *   PENDULUM_INTEGER_INPUT 1       the voltage u is an Integer input (a discrete level, in volts;
 *                                  default 0: Real);
 *   PENDULUM_BOOLEAN_INPUT 1       the input is a Boolean switch u_positive: the voltage is +u_max
 *                                  when true, -u_max when false (bang-bang; default 0), unless the
 *                                  fixed Boolean parameter `reversed` (default false) swaps them;
 *   PENDULUM_MODEL_EXCHANGE 1      for fmi2_me.c: the derivatives as locals and the sample period
 *                                  of the time events instead of the sub-step count (default 0).
 *
 * Value references in order: J m g l b K R u_max omega_max, [alpha0 alpha_dot0 | sample_period],
 * [u | u_positive], alpha alpha_dot, [n_substeps | der(alpha) der(alpha_dot)], [reversed].
 */
#ifndef LSPI_PENDULUM_MODEL_H
#define LSPI_PENDULUM_MODEL_H

#include <math.h>

#include "pendulum_equations.h"
#include "pendulum_parameters.h" /* the rows of J ... R, u_max, omega_max */
#include "plant_model.h"

#if !defined(PENDULUM_MODEL_IDENTIFIER) || !defined(PENDULUM_GUID)
#error "define PENDULUM_MODEL_IDENTIFIER and PENDULUM_GUID before including pendulum_model.h"
#endif
#ifndef PENDULUM_START_PARAMETERS
#define PENDULUM_START_PARAMETERS 1
#endif
#ifndef PENDULUM_HAS_INPUT
#define PENDULUM_HAS_INPUT 1
#endif
#ifndef PENDULUM_MODEL_EXCHANGE
#define PENDULUM_MODEL_EXCHANGE 0
#endif
#ifndef PENDULUM_INTEGER_INPUT
#define PENDULUM_INTEGER_INPUT 0
#endif
#ifndef PENDULUM_BOOLEAN_INPUT
#define PENDULUM_BOOLEAN_INPUT 0
#endif
#if PENDULUM_MODEL_EXCHANGE
#include "plant_model_me.h"
#endif

enum {
    PENDULUM_PHYSICAL_VRS,
    PENDULUM_LIMIT_VRS,
#if PENDULUM_START_PARAMETERS
    VR_ALPHA0,
    VR_ALPHA_DOT0,
#endif
#if PENDULUM_MODEL_EXCHANGE
    VR_SAMPLE_PERIOD,
#endif
#if PENDULUM_HAS_INPUT
    VR_U,
#endif
    VR_ALPHA,
    VR_ALPHA_DOT,
#if PENDULUM_MODEL_EXCHANGE
    VR_DER_ALPHA,
    VR_DER_ALPHA_DOT,
#else
    VR_N_SUBSTEPS,
#endif
#if PENDULUM_HAS_INPUT && PENDULUM_BOOLEAN_INPUT
    VR_REVERSED,
#endif
    N_VARIABLES
};

/* With start parameters the outputs start at 0 until initialization; in the start-value style
 * their start values are the initial state (hanging down, at rest) and may be set. */
#if PENDULUM_START_PARAMETERS
#define PENDULUM_ALPHA_START 0.0
#define PENDULUM_SETTABLE_START 0
#else
#define PENDULUM_ALPHA_START (-PENDULUM_PI)
#define PENDULUM_SETTABLE_START 1
#endif

static const PlantVariable variables[N_VARIABLES] = {
    /* name          type          causality        variability       start     min   max  open settable start */
    PENDULUM_PHYSICAL_ROWS,
    PENDULUM_LIMIT_ROWS,
#if PENDULUM_START_PARAMETERS
    {"alpha0",      PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,     -PENDULUM_PI, -PENDULUM_INF, PENDULUM_INF, 0, 0},
    {"alpha_dot0",  PLANT_REAL,    PLANT_PARAMETER, PLANT_FIXED,      0.0,     -PENDULUM_INF, PENDULUM_INF, 0, 0},
#endif
#if PENDULUM_MODEL_EXCHANGE
    {"sample_period", PLANT_REAL,  PLANT_PARAMETER, PLANT_FIXED,      0.005,    0.0,  PENDULUM_INF, 0, 0},
#endif
#if PENDULUM_HAS_INPUT && PENDULUM_BOOLEAN_INPUT
    {"u_positive",  PLANT_BOOLEAN, PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,      0.0,  1.0, 0, 0},
#elif PENDULUM_HAS_INPUT && PENDULUM_INTEGER_INPUT
    {"u",           PLANT_INTEGER, PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,     -1e6, 1e6, 0, 0},
#elif PENDULUM_HAS_INPUT
    {"u",           PLANT_REAL,    PLANT_INPUT,     PLANT_CONTINUOUS, 0.0,     -PENDULUM_INF, PENDULUM_INF, 0, 0},
#endif
    {"alpha",       PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, PENDULUM_ALPHA_START, -PENDULUM_INF, PENDULUM_INF, 0, PENDULUM_SETTABLE_START},
    {"alpha_dot",   PLANT_REAL,    PLANT_OUTPUT,    PLANT_CONTINUOUS, 0.0,     -PENDULUM_INF, PENDULUM_INF, 0, PENDULUM_SETTABLE_START},
#if PENDULUM_MODEL_EXCHANGE
    {"der(alpha)",  PLANT_REAL,    PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,     -PENDULUM_INF, PENDULUM_INF, 0, 0},
    {"der(alpha_dot)", PLANT_REAL, PLANT_LOCAL,     PLANT_CONTINUOUS, 0.0,     -PENDULUM_INF, PENDULUM_INF, 0, 0},
#else
    {"n_substeps",  PLANT_INTEGER, PLANT_PARAMETER, PLANT_FIXED,      1.0,      1.0,  1e6, 0, 0},
#endif
#if PENDULUM_HAS_INPUT && PENDULUM_BOOLEAN_INPUT
    {"reversed",    PLANT_BOOLEAN, PLANT_PARAMETER, PLANT_FIXED,      0.0,      0.0,  1.0, 0, 0},
#endif
};

static void derivatives(const double *v, const double *x, int mode, double *dx) {
    const PendulumParameters p = {v[VR_J], v[VR_M], v[VR_G], v[VR_L], v[VR_B],
                                  v[VR_K], v[VR_R], v[VR_U_MAX], v[VR_OMEGA_MAX]};
    (void)mode;
#if PENDULUM_HAS_INPUT && PENDULUM_BOOLEAN_INPUT
    /* (a Boolean parameter for the hosts' tests of setting one) */
    pendulum_derivatives(&p, (v[VR_U] != 0.0) != (v[VR_REVERSED] != 0.0) ? v[VR_U_MAX] : -v[VR_U_MAX], x, dx);
#elif PENDULUM_HAS_INPUT
    pendulum_derivatives(&p, v[VR_U], x, dx);
#else
    pendulum_derivatives(&p, 0.0, x, dx);
#endif
}

static void after_step(const double *v, double *x) { pendulum_after_step(v[VR_OMEGA_MAX], x); }

const PlantModel plant_model = {
    PENDULUM_MODEL_IDENTIFIER,
    PENDULUM_GUID,
    N_VARIABLES,
    variables,
    2,
    {VR_ALPHA, VR_ALPHA_DOT},
#if PENDULUM_START_PARAMETERS
    {VR_ALPHA0, VR_ALPHA_DOT0},
#else
    {VR_ALPHA, VR_ALPHA_DOT}, /* the initial state: the outputs' own start values */
#endif
#if PENDULUM_MODEL_EXCHANGE
    PLANT_NO_VARIABLE, /* no sub-step count: the importer integrates */
#else
    VR_N_SUBSTEPS,
#endif
    NULL,
    derivatives,
    after_step,
};

#if PENDULUM_MODEL_EXCHANGE
const PlantModelExchange plant_model_exchange = {
    {VR_DER_ALPHA, VR_DER_ALPHA_DOT},
    VR_SAMPLE_PERIOD,
};
#endif

#endif /* LSPI_PENDULUM_MODEL_H */
