"""Do the direct solve and Sherman-Morrison learn the same? AOLSPI on the pendulum FMU (native host),
Table 5 settings, 300 trials of 150 steps, for a few seeds: the score (37) every 50 trials, the final
|D|, failed solves and the wall time of each solver.

    python bench/solver_equivalence.py [--seeds 1 2 3] [--trials 300]
"""

from __future__ import annotations

import argparse
import time

import lspi
from lspi import tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--trials", type=int, default=300)
    args = parser.parse_args()
    env = tasks.make_environment("pendulum_swingup", backend="native")
    print(f"{'seed':>4}  {'solver':<16}  scores (37) every 50 trials{'':<28}  |D|  failed  seconds")
    for seed in args.seeds:
        for solver in ("direct", "sherman-morrison"):
            agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), M=2, mu0=0.5, seed=seed, solver=solver)
            start = time.perf_counter()
            scores = []
            for trial in range(1, args.trials + 1):
                agent.learn(env, 1, 150)
                if trial % 50 == 0:
                    scores.append(f"{tasks.score(agent, env):.1f}")
            seconds = time.perf_counter() - start
            print(f"{seed:>4}  {solver:<16}  {' '.join(scores):<55}  {agent.dictionary_size:>3}  "
                  f"{agent.failed_solves:>6}  {seconds:7.1f}")


if __name__ == "__main__":
    main()
