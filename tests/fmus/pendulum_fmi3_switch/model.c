/*
 * pendulum_fmi3_switch - test FMU (issue 12): pendulum_switch as an FMI 3.0 co-simulation FMU
 * (plants/common/fmi3_cosim.c): a Boolean input u_positive drives the motor bang-bang (+u_max when
 * true, -u_max when false). Same table, equations and integration as the FMI 2.0 plants, so its
 * trajectories are the shipped pendulum's with u = +-3 V bit for bit.
 */
#define PENDULUM_MODEL_IDENTIFIER "pendulum_fmi3_switch"
#define PENDULUM_GUID "{c1e7f508-93ab-4d26-8f41-0b6a2d9e7c35}"
#define PENDULUM_BOOLEAN_INPUT 1
#include "pendulum_model.h"
