/*
 * pendulum_parameters.h - the DC-motor pendulum's physical parameters (J m g l b K R) and limits
 * (u_max omega_max) as rows of a PlantModel variable table (plant_model.h), with their value
 * reference names, written once for every table that has them: pendulum_model.h (the shipped plant
 * and its export styles) and tests/fmus/pendulum_stiff_me, which puts its inductance L between the
 * two groups. The values are Busoniu's ApproxRL `ipsetup` (GUIDE section 3).
 *
 * In the including file's enum:   PENDULUM_PHYSICAL_VRS, [its own], PENDULUM_LIMIT_VRS, ...
 * In its table, in the same order: PENDULUM_PHYSICAL_ROWS, [its own], PENDULUM_LIMIT_ROWS, ...
 */
#ifndef LSPI_PENDULUM_PARAMETERS_H
#define LSPI_PENDULUM_PARAMETERS_H

#include <math.h>

#include "pendulum_equations.h" /* PENDULUM_PI */
#include "plant_model.h"

#define PENDULUM_INF HUGE_VAL

#define PENDULUM_PHYSICAL_VRS VR_J, VR_M, VR_G, VR_L, VR_B, VR_K, VR_R
#define PENDULUM_LIMIT_VRS VR_U_MAX, VR_OMEGA_MAX

/* name          type          causality        variability       start     min   max  open settable start */
#define PENDULUM_PHYSICAL_ROWS                                                                              \
    {"J",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    1.91e-4,  0.0,  PENDULUM_INF, 1, 0},     \
    {"m",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.055,    0.0,  PENDULUM_INF, 0, 0},     \
    {"g",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.81,    -PENDULUM_INF, PENDULUM_INF, 0, 0}, \
    {"l",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.042,    0.0,  PENDULUM_INF, 0, 0},     \
    {"b",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3e-6,     0.0,  PENDULUM_INF, 0, 0},     \
    {"K",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    0.0536,  -PENDULUM_INF, PENDULUM_INF, 0, 0}, \
    {"R",           PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    9.5,      0.0,  PENDULUM_INF, 1, 0}

#define PENDULUM_LIMIT_ROWS                                                                                 \
    {"u_max",       PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    3.0,      0.0,  PENDULUM_INF, 0, 0},     \
    {"omega_max",   PLANT_REAL,    PLANT_PARAMETER, PLANT_TUNABLE,    15.0 * PENDULUM_PI, 0.0, PENDULUM_INF, 1, 0}

#endif /* LSPI_PENDULUM_PARAMETERS_H */
