"""End to end: AOLSPI learns the DC-motor pendulum swing-up (section 4.2, Table 5 settings)."""

from __future__ import annotations

import lspi
from standins import PENDULUM_S0, pendulum_environment


def test_aolspi_improves_the_pendulum_score_37_within_60_trials():
    env = pendulum_environment()
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), M=2, mu0=0.5, gamma=0.99, k_theta=5,
                        epsilon=0.95, epsilon_min=0.05, seed=1)
    initial = agent.evaluate(env, PENDULUM_S0, 50)  # theta = 0: u = 0 everywhere
    agent.learn(env, 60, 150)
    learnt = agent.evaluate(env, PENDULUM_S0, 50)
    # Measured: -2308 before, -2026 after (a hand-tuned PD law u = -10 alpha - 0.5 alpha' scores -2042).
    assert learnt > initial + 150, (initial, learnt)
    assert 60 <= agent.dictionary_size <= 200
    assert agent.failed_solves == 0
