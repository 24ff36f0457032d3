/*
 * two_link_arm - the shipped FMI 2.0 co-simulation FMU of the two-link arm (plants/common/
 * fmi2_cosim.c); the variables and equations are arm_model.h's, which the test FMUs of other
 * export styles share (tests/fmus/arm_me).
 */
#define ARM_MODEL_IDENTIFIER "two_link_arm"
#define ARM_GUID "{8e41c7d2-5b93-4a6f-b0e8-2d7c9f14a3b6}"
#include "arm_model.h"
