"""Cost of the width population (lspi.WidthPopulation) against the fixed-width agent.

On the pendulum task (AOLSPI, the library's defaults, Sherman-Morrison solver), all in one run:

- each default candidate width learning on its own (``Aolspi.from_env(env, width=w)``);
- the population of the four, selecting by validation (the default) and by TD error (no
  validation episodes: the per-step cost alone);
- a reference population written in Python: one member acts, every member's ``update`` is called
  from a Python loop (no selection), the obvious implementation without the C++ population.

Prints a table (microseconds per learning step, final |D|, score (37)) and writes
``bench-results/population.json``.

    python bench/population.py            # 100 trials x 150 steps per row (about a minute)
    python bench/population.py --quick    # 10 trials
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def _timed_learn(agent, env, trials: int, steps: int) -> float:
    started = time.perf_counter()
    agent.learn(env, trials, steps)
    return time.perf_counter() - started


def _python_population(members, env, trials: int, steps: int, seed: int) -> float:
    """The population by hand: the 0.1 member acts epsilon-greedily, every member learns."""
    from lspi import _core

    schedule = _core.ExplorationSchedule(0.95, 0.05, steps, _core.ExplorationClock.PER_TRIAL)
    rng = np.random.default_rng(seed)
    actor = members[1]
    started = time.perf_counter()
    for _ in range(trials):
        state = env.reset(int(rng.integers(2**31)))
        for t in range(steps):
            action = actor.act(state, schedule.at(t, actor.steps))
            next_state, reward, terminal, _ = env.step(action)
            for member in members:
                member.update(state, action, reward, next_state, terminal)
            state = next_state
    return time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--quick", action="store_true", help="10 trials")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=REPO / "bench-results" / "population.json")
    args = parser.parse_args(argv)
    trials = 10 if args.quick else args.trials
    steps = 150

    import lspi
    from lspi.population import DEFAULT_WIDTHS
    from lspi.tasks import make_environment, score

    env = make_environment("pendulum_swingup")
    rows = []
    for width in DEFAULT_WIDTHS:
        agent = lspi.Aolspi.from_env(env, width=width, seed=args.seed, solver="sherman-morrison")
        seconds = _timed_learn(agent, env, trials, steps)
        rows.append({"row": f"fixed width {width:g}", "us_per_step": 1e6 * seconds / agent.steps,
                     "dictionary_size": agent.dictionary_size, "score": score(agent, env)})
    fixed = {r["row"]: r for r in rows}
    for selection in ("validation", "td-error"):
        pop = lspi.WidthPopulation.from_env(env, seed=args.seed, solver="sherman-morrison",
                                            population={"selection": selection})
        seconds = _timed_learn(pop, env, trials, steps)
        rows.append({"row": f"population ({selection})", "us_per_step": 1e6 * seconds / pop.steps,
                     "dictionary_size": [m.dictionary_size for m in pop.members], "score": score(pop, env),
                     "selected_width": pop.widths[pop.selected]})
    members = [lspi.Aolspi.from_env(env, width=w, seed=args.seed, solver="sherman-morrison") for w in DEFAULT_WIDTHS]
    seconds = _python_population(members, env, trials, steps, args.seed)
    rows.append({"row": "reference: population as a Python loop", "us_per_step": 1e6 * seconds / members[0].steps,
                 "dictionary_size": [m.dictionary_size for m in members], "score": None})

    narrowest = fixed[f"fixed width {DEFAULT_WIDTHS[0]:g}"]["us_per_step"]
    total_fixed = sum(fixed[f"fixed width {w:g}"]["us_per_step"] for w in DEFAULT_WIDTHS)
    print(f"Width population on the pendulum: {trials} trials x {steps} steps per row, seed {args.seed}")
    print(f"{'row':42s} {'us/step':>9s} {'x narrowest':>12s} {'|D|':>20s} {'score (37)':>11s}")
    for r in rows:
        r["ratio_to_narrowest"] = r["us_per_step"] / narrowest
        score_text = "" if r["score"] is None else f"{r['score']:.1f}"
        print(f"{r['row']:42s} {r['us_per_step']:9.1f} {r['ratio_to_narrowest']:12.2f} "
              f"{str(r['dictionary_size']):>20s} {score_text:>11s}")
    print(f"sum of the four fixed-width rows: {total_fixed:.1f} us/step")
    result = {"trials": trials, "steps_per_trial": steps, "seed": args.seed, "widths": list(DEFAULT_WIDTHS),
              "rows": rows, "sum_of_fixed_us_per_step": total_fixed,
              "machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                          "cpus": os.cpu_count(), "loadavg": os.getloadavg()}}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
