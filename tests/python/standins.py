"""Plant stand-ins written in NumPy from GUIDE section 3, independent of the FMUs and of the C++ code."""

from __future__ import annotations

import numpy as np

import lspi

PI = np.pi
J, M_, G, L, B, K, R = 1.91e-4, 0.055, 9.81, 0.042, 3e-6, 0.0536, 9.5
TS = 0.005


def pendulum_rhs(x: np.ndarray, u: float) -> np.ndarray:
    alpha, omega = x
    return np.array([omega, (M_ * G * L * np.sin(alpha) - B * omega - K * K / R * omega + K / R * u) / J])


def pendulum_step(x: np.ndarray, u: float) -> np.ndarray:
    """One 5 ms RK4 step of (36), u saturated, then angle wrapped and speed clipped."""
    u = float(np.clip(u, -3.0, 3.0))
    k1 = pendulum_rhs(x, u)
    k2 = pendulum_rhs(x + 0.5 * TS * k1, u)
    k3 = pendulum_rhs(x + 0.5 * TS * k2, u)
    k4 = pendulum_rhs(x + TS * k3, u)
    y = x + TS / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    y[0] = (y[0] + PI) % (2 * PI) - PI
    y[1] = np.clip(y[1], -15 * PI, 15 * PI)
    return y


def pendulum_environment() -> lspi.FunctionEnvironment:
    def step(x, u):
        reward = -5.0 * x[0] ** 2 - 0.1 * x[1] ** 2 - u * u  # at the current state
        return pendulum_step(np.asarray(x, dtype=float), u), reward, False

    def initial(rng):
        return rng.uniform([-PI, -15 * PI], [PI, 15 * PI])

    return lspi.FunctionEnvironment(step, initial, 2)


#: S_0 of section 4.2.
PENDULUM_S0 = np.array([[a, w] for a in (-PI, -PI / 2, 0, PI / 2, PI)
                        for w in (-10 * PI, -3 * PI, -PI, 0, PI, 3 * PI, 10 * PI)])
