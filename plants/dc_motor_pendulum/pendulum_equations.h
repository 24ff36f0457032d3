/*
 * pendulum_equations.h - the DC-motor pendulum's equations (paper section 4.2, eq. (36)), shared by
 * its FMU (model.c) and by the test FMUs that package the same plant in other export styles
 * (tests/fmus/), so that every style computes bit for bit the same trajectory.
 */
#ifndef LSPI_PENDULUM_EQUATIONS_H
#define LSPI_PENDULUM_EQUATIONS_H

#include <math.h>

#define PENDULUM_PI 3.14159265358979323846

typedef struct {
    double J, m, g, l, b, K, R, u_max, omega_max;
} PendulumParameters;

static double pendulum_clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* alpha'' = (m g l sin(alpha) - b alpha' - K^2/R alpha' + K/R u) / J, u saturated to [-u_max, u_max]. */
static void pendulum_derivatives(const PendulumParameters *p, double u_in, const double *x, double *dx) {
    const double u = pendulum_clamp(u_in, -p->u_max, p->u_max);
    const double K = p->K, R = p->R;
    dx[0] = x[1];
    dx[1] = (p->m * p->g * p->l * sin(x[0]) - p->b * x[1] - K * K / R * x[1] + K / R * u) / p->J;
}

/* After every communication step: the angle wrapped into [-pi, pi), the speed clipped. */
static void pendulum_after_step(double omega_max, double *x) {
    double a = fmod(x[0] + PENDULUM_PI, 2.0 * PENDULUM_PI); /* in (-2 pi, 2 pi) */
    if (a < 0.0) a += 2.0 * PENDULUM_PI;
    a -= PENDULUM_PI;
    if (a >= PENDULUM_PI) a -= 2.0 * PENDULUM_PI; /* rounding can land exactly on +pi */
    x[0] = a;
    x[1] = pendulum_clamp(x[1], -omega_max, omega_max);
}

#endif /* LSPI_PENDULUM_EQUATIONS_H */
