/*
 * arm_me - test FMU (issue 12): the two-link arm of plants/two_link_arm as an FMI 2.0 Model
 * Exchange FMU (built with plants/common/fmi2_me.c), for the native Model Exchange host with
 * several Real inputs. Same variables and equations (arm_model.h); the wrap and clip after every
 * communication step happen at time events every sample_period seconds (plant_model_me.h).
 */
#define ARM_MODEL_IDENTIFIER "arm_me"
#define ARM_GUID "{3c7a9e14-6b2d-4f80-a5e1-9d4b2c7f0e38}"
#define ARM_MODEL_EXCHANGE 1
#include "arm_model.h"
