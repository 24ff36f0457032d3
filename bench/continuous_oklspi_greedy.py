#!/usr/bin/env python3
"""The greedy action of continuous-action OKLSPI (issue 14): C++ ascents against a NumPy grid.

Learns a continuous-action OKLSPI on the pendulum with the study's settings (presets/pendulum.toml,
variant "OKLSPI continuous actions"; ``--trials`` trials of 150 steps, seed 1), so that the
dictionary has the size the study's runs reach, then on ``--states`` random states of S_p:

- C++: the agent's greedy action (``greedy_batch``, one C++ loop: the kernel vector over the
  state, the weights, and the ascents of gaussian_sum_argmax.hpp), microseconds per state;
- NumPy, in the same run: Q(s, a) on a grid of the action interval (601 points, spacing 0.01,
  all entries at once as one (|D|, grid) kernel matrix) and its argmax, microseconds per state;
- accuracy: how often, and by how much, Q(s, greedy) is below the maximum of a 6001-point grid,
  on the learnt agent and on ``--sets`` random Gaussian sums (``_core.gaussian_sum_argmax``).

    python bench/continuous_oklspi_greedy.py [--trials 150] [--states 2000] [--sets 10000]
        [--out bench-results/continuous_oklspi_greedy.json]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from report import time_per_unit, write_report  # noqa: E402  (bench/report.py)

LOW, HIGH = -3.0, 3.0
S_LOW = np.array([-np.pi, -15 * np.pi])


def learnt_agent(trials: int):
    import lspi
    import lspi.tasks
    from lspi.studies.agent_factory import make_agent
    from lspi.studies.config import resolve

    config = resolve("pendulum")
    variant = next(v for v in config.variants if v.label == "OKLSPI continuous actions")

    agent = make_agent(variant, seed=1)
    env = lspi.tasks.make_environment("pendulum_swingup")
    started = time.perf_counter()
    agent.learn(env, trials, config.steps_per_trial)
    return agent, variant, time.perf_counter() - started


def numpy_q_grid(dictionary: np.ndarray, theta: np.ndarray, sigma: np.ndarray, s: np.ndarray,
                 grid: np.ndarray) -> np.ndarray:
    """Q(s, a) on the grid from (8) with the kernel (34): the state part once, the action part as
    a (|D|, grid) matrix."""
    ks = np.exp(-0.5 * np.sum((dictionary[:, :-1] - s) ** 2 / sigma[:-1], axis=1))
    ka = np.exp(-0.5 * (dictionary[:, -1:] - grid[None, :]) ** 2 / sigma[-1])
    return (theta * ks) @ ka


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=150)
    parser.add_argument("--states", type=int, default=2000)
    parser.add_argument("--sets", type=int, default=10000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=HERE.parent / "bench-results" / "continuous_oklspi_greedy.json")
    args = parser.parse_args()
    from lspi import _core

    agent, variant, learn_seconds = learnt_agent(args.trials)
    core = agent._agent
    dictionary, theta, sigma = np.asarray(core.dictionary), np.asarray(core.theta), np.asarray(core.sigma)
    rng = np.random.default_rng(7)
    states = rng.uniform(S_LOW, -S_LOW, size=(args.states, 2))

    cpp_us = time_per_unit(lambda: (core.greedy_batch(states), len(states))[1], args.repeats)
    coarse = np.linspace(LOW, HIGH, 601)

    def numpy_grid() -> int:
        for s in states:
            values = numpy_q_grid(dictionary, theta, sigma, s, coarse)
            coarse[int(np.argmax(values))]
        return len(states)

    numpy_us = time_per_unit(numpy_grid, max(1, args.repeats // 2))

    # accuracy on the learnt agent: Q at the greedy action against a 6001-point grid
    fine = np.linspace(LOW, HIGH, 6001)
    greedy = np.asarray(core.greedy_batch(states))
    gaps = []
    for s, a in zip(states, greedy):
        grid_max = float(numpy_q_grid(dictionary, theta, sigma, s, fine).max())
        q = float(numpy_q_grid(dictionary, theta, sigma, s, np.array([a]))[0])
        gaps.append((grid_max - q) / max(1.0, abs(grid_max)))
    gaps_v = np.array(gaps)

    # accuracy on random Gaussian sums (1-24 terms of mixed sign, widths 0.18-2.2, centres in [-4, 4])
    set_gaps = []
    for _ in range(args.sets):
        n = int(rng.integers(1, 25))
        variance = 10.0 ** rng.uniform(-1.5, 0.7)
        centres = rng.uniform(-4.0, 4.0, n)
        weights = rng.uniform(-1.0, 1.0, n) * 10.0 ** rng.uniform(-3.0, 0.0, n)
        _, value = _core.gaussian_sum_argmax(centres, weights, variance, LOW, HIGH)
        grid_max = float((weights @ np.exp(-0.5 * (centres[:, None] - fine[None, :]) ** 2 / variance)).max())
        set_gaps.append((grid_max - value) / max(1.0, abs(grid_max)))
    set_gaps_v = np.array(set_gaps)

    rows = [
        {"what": "learnt agent", "cases": int(gaps_v.size), "within_1e-9": int(np.sum(gaps_v <= 1e-9)),
         "worst_relative_shortfall": float(gaps_v.max())},
        {"what": "random Gaussian sums", "cases": int(set_gaps_v.size), "within_1e-9": int(np.sum(set_gaps_v <= 1e-9)),
         "worst_relative_shortfall": float(set_gaps_v.max())},
    ]
    print(f"Continuous-action OKLSPI on the pendulum, |D| = {core.dictionary_size} after {args.trials} trials "
          f"(learnt in {learn_seconds:.1f} s); sigma = {sigma.tolist()}")
    header = f"{'greedy action':<34} {'median us':>10} {'min us':>8}"
    print(header)
    print("-" * len(header))
    print(f"{'C++ ascents (greedy_batch)':<34} {np.median(cpp_us):>10.2f} {min(cpp_us):>8.2f}")
    print(f"{'NumPy grid, 601 points':<34} {np.median(numpy_us):>10.2f} {min(numpy_us):>8.2f}")
    print(f"NumPy / C++: {np.median(numpy_us) / np.median(cpp_us):.1f}")
    print()
    header = f"{'accuracy against a 6001-point grid':<34} {'cases':>7} {'within 1e-9':>12} {'worst shortfall':>16}"
    print(header)
    print("-" * len(header))
    for row in rows:
        print(f"{row['what']:<34} {row['cases']:>7} {row['within_1e-9']:>12} {row['worst_relative_shortfall']:>16.3g}")
    write_report(args.out, {"benchmark": "continuous_oklspi_greedy", "dictionary_size": int(core.dictionary_size),
                            "trials": args.trials, "variant": variant.label, "cpp_us": cpp_us, "numpy_grid_us": numpy_us,
                            "numpy_grid_points": int(coarse.size), "accuracy": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
