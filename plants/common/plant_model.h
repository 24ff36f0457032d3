/*
 * plant_model.h - the interface between a plant's equations (model.c) and the
 * shared FMI 2.0 wrappers (fmi2_cosim.c for co-simulation, fmi2_me.c for Model
 * Exchange, which also needs plant_model_me.h).
 *
 * A model describes its variables in a table whose index is the value
 * reference, gives its continuous states as pairs (output variable, initial
 * value parameter), and supplies the right-hand side of its ODE. The wrapper
 * does everything FMI: the state machine, argument checks, logging, and the
 * fixed-step RK4 integration of one communication step in n equal sub-steps.
 *
 * Conventions
 * - value reference = index into PlantModel.variables; every variable has a
 *   unique value reference, whatever its type.
 * - Real values live in one array `v` (indexed by value reference) that the
 *   model's functions read parameters and inputs from; Integer values in a
 *   second array that the wrapper reads (the sub-step count), and also in `v`
 *   as doubles (exact: they are 32-bit), so that a model reads an Integer
 *   input (a discrete level) or a Boolean one (a switch: 0.0 or 1.0) as it
 *   reads a Real one.
 * - Inputs are held constant over a communication step (zero-order hold).
 * - Piecewise-smooth right-hand sides: a model may supply `mode(x)`, an integer
 *   that selects the smooth piece of the right-hand side valid at x. Inside one
 *   RK4 stage evaluation the mode is frozen; when the mode at the end of a
 *   sub-step differs from the mode at its start, the wrapper locates the switch
 *   by bisection on the step length and restarts RK4 there with the new mode,
 *   so the method keeps its 4th order across the switch.
 */
#ifndef LSPI_PLANT_MODEL_H
#define LSPI_PLANT_MODEL_H

#include <stddef.h>

#define PLANT_MAX_VARIABLES 32
#define PLANT_MAX_STATES 4

/* PLANT_BOOLEAN: start, min, max 0 or 1 (fmi2Boolean, fmi3Boolean); the model reads it from v as
 * 0.0 or 1.0. */
typedef enum { PLANT_REAL, PLANT_INTEGER, PLANT_BOOLEAN } PlantType;

/* PLANT_LOCAL: computed, never set by the importer (the state derivatives of a Model Exchange
 * FMU, see plant_model_me.h). */
typedef enum { PLANT_PARAMETER, PLANT_INPUT, PLANT_OUTPUT, PLANT_LOCAL } PlantCausality;

/* PLANT_FIXED parameters may be set only before fmi2ExitInitializationMode,
 * PLANT_TUNABLE ones also between steps; inputs and outputs are continuous. */
typedef enum { PLANT_FIXED, PLANT_TUNABLE, PLANT_CONTINUOUS } PlantVariability;

typedef struct {
    const char *name;
    PlantType type;
    PlantCausality causality;
    PlantVariability variability;
    double start;     /* start value (outputs: value before initialization) */
    double min;       /* admissible range for values set by the importer */
    double max;
    int min_exclusive; /* nonzero: the value must be strictly greater than min */
    /* nonzero for an output whose start value the importer may set before
     * fmi2ExitInitializationMode (initial="exact" in the model description): a
     * state whose initial value is its own start value, as modelling tools
     * export states, instead of a separate start parameter. */
    int settable_start;
} PlantVariable;

typedef struct {
    const char *model_identifier;
    const char *guid; /* must equal the guid attribute of modelDescription.xml */
    size_t n_variables;
    const PlantVariable *variables;
    size_t n_states;
    /* state i is reported in Real output state_output[i] and starts from the
     * value of the Real variable state_start[i] at fmi2ExitInitializationMode:
     * a parameter, or the output itself when it has settable_start */
    unsigned state_output[PLANT_MAX_STATES];
    unsigned state_start[PLANT_MAX_STATES];
    unsigned substeps; /* value reference of the Integer sub-step count */
    /* optional (NULL for a smooth model): the smooth piece valid at x */
    int (*mode)(const double *v, const double *x);
    /* dx = f(x, inputs, parameters) with the piece `mode` (0 if mode is NULL) */
    void (*derivatives)(const double *v, const double *x, int mode, double *dx);
    /* optional: applied to the state once after every communication step */
    void (*after_step)(const double *v, double *x);
} PlantModel;

/* Defined by each model.c. */
extern const PlantModel plant_model;

#endif /* LSPI_PLANT_MODEL_H */
