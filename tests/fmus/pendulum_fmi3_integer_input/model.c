/*
 * pendulum_fmi3_integer_input - test FMU (issue 12): pendulum_integer_input as an FMI 3.0
 * co-simulation FMU (plants/common/fmi3_cosim.c): the voltage u is an Int32 input (a discrete
 * level in volts). Same table, equations and integration as the FMI 2.0 plants, so with integral
 * voltages its trajectories are the shipped pendulum's bit for bit.
 */
#define PENDULUM_MODEL_IDENTIFIER "pendulum_fmi3_integer_input"
#define PENDULUM_GUID "{8d3c1a72-5e4f-4b09-a6d2-3f7e9b1c0a58}"
#define PENDULUM_INTEGER_INPUT 1
#include "pendulum_model.h"
