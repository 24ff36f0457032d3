"""The pendulum with Table 5's hand-set widths against the automatic widths (docs/results.md,
"Kernel widths that set themselves"): AOLSPI with sigma = (0.2, 50), the paper's settings, and
lspi.WidthPopulation.from_env, from the same seeds, score (37) after the trials.

    python examples/python/table5_vs_automatic.py [TRIALS] [RUNS]    # default 300 10, ~2 min on 2 cores
"""

from __future__ import annotations

import sys
from multiprocessing import Pool

import numpy as np

import lspi
from lspi import tasks


def run(job):
    variant, k, trials = job
    seed = int(np.random.SeedSequence(1, spawn_key=(k,)).generate_state(1, np.uint32)[0])
    env = tasks.make_environment("pendulum_swingup")
    if variant == "Table 5":
        agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), M=2, mu0=0.5, p_e=1.0, gamma=0.99, k_theta=5,
                            epsilon=0.95, epsilon_min=0.05, seed=seed, solver="sherman-morrison")
    else:
        agent = lspi.WidthPopulation.from_env(env, seed=seed, solver="sherman-morrison")
    agent.learn(env, trials, 150)
    return variant, tasks.score(agent, env)


def main(trials: int = 300, runs: int = 10) -> None:
    jobs = [(v, k, trials) for k in range(runs) for v in ("Table 5", "automatic")]
    with Pool(2) as pool:
        results = pool.map(run, jobs)
    for variant in ("Table 5", "automatic"):
        scores = np.array([s for v, s in results if v == variant])
        ci = 1.96 * scores.std(ddof=1) / np.sqrt(scores.size)
        print(f"{variant:10s} {runs} runs x {trials} trials: score (37) {scores.mean():.1f} ± {ci:.1f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
