/*
 * arm_fmi3 - test FMU (issue 12): the two-link arm of plants/two_link_arm as an FMI 3.0
 * co-simulation FMU, built with plants/common/fmi3_cosim.c instead of fmi2_cosim.c, for the native
 * FMI 3.0 host with several Float64 inputs (Fmi3VectorSimulator). The variable table and the
 * equations are the shipped plant's (arm_model.h), and both wrappers integrate with
 * plants/common/plant_integrate.h, so its trajectories equal the FMI 2.0 arm's bit for bit.
 */
#define ARM_MODEL_IDENTIFIER "arm_fmi3"
#define ARM_GUID "{4d2b8f61-9a3e-4c57-b1d0-7e6f2a9c5b13}"
#include "arm_model.h"
