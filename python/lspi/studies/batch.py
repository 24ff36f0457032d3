"""``lspi study batch``: the batch baselines LSPI and KLSPI (Table 1) from logged data.

On the car on the hill and the DC-motor pendulum, for each dataset size n: n one-step transitions
from uniformly drawn states (the tasks' initial-state boxes are their whole state spaces) with
uniformly random actions ({-4, 4} for the car, {-3, 0, 3} V for the pendulum), then

- LSPI (RBF grid x the action basis: the car's two actions, the pendulum's Chebyshev M = 2 on
  [-3, 3], as OLSPI in the paper) and KLSPI (ALD dictionary over [s; a]), each keeping the last
  iterate and, with policy selection, the iterate of best greedy return from validation starts
  that are not the score's S_0 (:class:`lspi.Validation`);
- on the car also "LSPI + basis selection": nine LSPI bases (7/8/9-point grids x three width
  pairs), each with policy selection, and the one whose kept iterate validates best
  (:func:`lspi.select_learner`);
- beside them the online agent of the paper for the plant (car: OKLSPI with Table 4's settings;
  pendulum: AOLSPI with Table 5's), learning online for the same number of transitions (n / 20
  trials of 20 steps on the car, n / 150 trials of 150 steps on the pendulum).

Every policy is scored by the task's score ((35) for the car, (37) for the pendulum). Writes
``results.json`` and ``summary.md`` into the output folder, replaced atomically as each run (plant,
size, run) finishes, so an interrupted study keeps its finished runs; the same command with the same
seed and ``max_iterations`` keeps the stored rows of those runs and computes only the rest.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from .._atomic import replaced

__all__ = ["run_batch", "SMALL_SIZES", "FULL_SIZES", "PLANTS"]

SMALL_SIZES = (5000, 20000)
FULL_SIZES = (5000, 20000, 50000)

PI = float(np.pi)

#: Per plant: the task, the behaviour's actions, validation starts (apart from S_0), the
#: validation horizon and discount, the batch learners' settings and the online agent's.
PLANTS: Dict[str, Dict[str, Any]] = {
    "car": {
        "task": "car_on_hill", "actions": [-4.0, 4.0], "gamma": 0.97,
        # S_0 is {(-0.8, 0), (-0.4, 0), (0, 0)}; these 21 lie between and around them (6 states
        # around S_0 gave 0.47, 0.18, 0.53 on three datasets; these 0.47, 0.51, 0.52)
        "validation": [[p, v] for p in (-0.9, -0.7, -0.5, -0.3, -0.1, 0.1, 0.3) for v in (-1.0, 0.0, 1.0)],
        "validation_steps": 100, "validation_discount": 0.97,
        # widths 0.12 and 0.16 of the ranges, beta = 1: the best of a sweep over 7/9/11-point grids,
        # widths 0.08-0.16 and beta in {1e-3, 1} on another dataset (seed 0; the study's are 1000 +)
        "lspi": {"sigma": [(0.12 * 2) ** 2, (0.16 * 6) ** 2], "grid": ([-1.0, -3.0], [1.0, 3.0], [7, 7]),
                 "actions": [-4.0, 4.0], "beta": 1.0},
        "klspi": {"sigma": [0.05, 0.5, 0.1], "actions": [-4.0, 4.0], "delta0": 0.5},
        # "LSPI + basis selection" (lspi.select_learner): 7/8/9-point grids x three width pairs
        # around the one above, each with policy selection; the best on the validation starts
        "lspi_pool": [{"sigma": [(wx * 2) ** 2, (wv * 6) ** 2], "grid": ([-1.0, -3.0], [1.0, 3.0], [k, k]),
                       "actions": [-4.0, 4.0], "beta": 1.0}
                      for k in (7, 8, 9) for wx, wv in ((0.10, 0.14), (0.12, 0.16), (0.14, 0.14))],
        "online": ("Oklspi", {"sigma": [0.1, 0.2, 0.1], "actions": [-4.0, 4.0], "mu0": 0.9, "gamma": 0.97,
                              "solver": "sherman-morrison"}, 20),
    },
    "pendulum": {
        "task": "pendulum_swingup", "actions": [-3.0, 0.0, 3.0], "gamma": 0.99,
        # S_0 is the 35 states of section 4.2 (alpha in {-pi, ..}, alpha' in {..}); these are off it
        "validation": [[0.5 * PI, 0.0], [-0.5 * PI, 0.0], [0.9 * PI, 3.0], [-0.9 * PI, -3.0], [0.25 * PI, 10.0]],
        "validation_steps": 100, "validation_discount": 1.0,
        "lspi": {"sigma": [0.2, 50.0], "grid": ([-PI, -15 * PI], [PI, 15 * PI], [11, 11]),
                 "action_range": (-3.0, 3.0), "M": 2, "policy_tolerance": 1e-6},
        "klspi": {"sigma": [0.2, 50.0, 0.1], "actions": [-3.0, 0.0, 3.0], "delta0": 0.5},
        "online": ("Aolspi", {"sigma": [0.2, 50.0], "action_range": (-3.0, 3.0), "M": 2, "mu0": 0.5,
                              "gamma": 0.99, "solver": "sherman-morrison"}, 150),
    },
}


def _one(plant: str, n: int, run: int, seed: int, max_iterations: int) -> List[Dict[str, Any]]:
    import lspi
    from lspi import tasks

    spec = PLANTS[plant]
    env = tasks.make_environment(spec["task"])
    data_seed = seed * 1000 + run
    data = lspi.TransitionDataset.collect(env, n, steps_per_episode=1, actions=spec["actions"], seed=data_seed)
    validation = lspi.Validation(env, np.asarray(spec["validation"]), spec["validation_steps"],
                                 discount=spec["validation_discount"])
    rows: List[Dict[str, Any]] = []
    for name, cls in (("LSPI", lspi.Lspi), ("KLSPI", lspi.Klspi)):
        for selection in (False, True):
            started = time.perf_counter()
            agent = cls(**spec[name.lower()], gamma=spec["gamma"], max_iterations=max_iterations)
            agent.learn(data, validation=validation if selection else None)
            rows.append({"plant": plant, "n": n, "run": run, "agent": name + (" + selection" if selection else ""),
                         "score": float(tasks.score(agent, env)), "seconds": time.perf_counter() - started,
                         "iterations": agent.iterations, "selected": agent.selected,
                         "converged": agent.converged, "features": agent.feature_count})
    if "lspi_pool" in spec:
        started = time.perf_counter()
        candidates = [lspi.Lspi(**settings, gamma=spec["gamma"], max_iterations=max_iterations)
                      for settings in spec["lspi_pool"]]
        chosen = lspi.select_learner(candidates, data, validation)
        rows.append({"plant": plant, "n": n, "run": run, "agent": "LSPI + basis selection",
                     "score": float(tasks.score(chosen, env)), "seconds": time.perf_counter() - started,
                     "iterations": chosen.iterations, "selected": chosen.selected, "converged": chosen.converged,
                     "features": chosen.feature_count,
                     "basis": next(r["candidate"] for r in chosen.basis_selection or [] if r["chosen"])})
    online_class, online_args, steps = spec["online"]
    started = time.perf_counter()
    online = getattr(lspi, online_class)(**online_args, seed=data_seed)
    online.learn(env, max(1, n // steps), steps)
    rows.append({"plant": plant, "n": n, "run": run, "agent": f"{online_class.upper()} online",
                 "score": float(tasks.score(online, env)), "seconds": time.perf_counter() - started,
                 "iterations": None, "selected": None, "converged": None, "features": online.feature_count})
    return rows


def _summary(rows: List[Dict[str, Any]]) -> str:
    lines = ["| plant | n | agent | score mean | score min / max | runs | mean s |", "|---|---|---|---|---|---|---|"]
    keys = sorted({(r["plant"], r["n"], r["agent"]) for r in rows}, key=lambda k: (k[0], k[1]))
    order = ["LSPI", "LSPI + selection", "LSPI + basis selection", "KLSPI", "KLSPI + selection"]
    keys.sort(key=lambda k: (k[0], k[1], order.index(k[2]) if k[2] in order else len(order)))
    for plant, n, agent in keys:
        group = [r for r in rows if (r["plant"], r["n"], r["agent"]) == (plant, n, agent)]
        scores = np.array([r["score"] for r in group])
        lines.append(f"| {plant} | {n} | {agent} | {scores.mean():.3f} | {scores.min():.3f} / {scores.max():.3f} | "
                     f"{len(group)} | {np.mean([r['seconds'] for r in group]):.1f} |")
    return "\n".join(lines)


def _agents(plant: str) -> List[str]:
    """The rows of one run, in order (as _one writes them)."""
    spec = PLANTS[plant]
    names = ["LSPI", "LSPI + selection", "KLSPI", "KLSPI + selection"]
    if "lspi_pool" in spec:
        names.append("LSPI + basis selection")
    return names + [f"{spec['online'][0].upper()} online"]


def _valid_row(row: Any) -> bool:
    """A stored row the summary can use: its keys of the right types, a finite score."""
    if not isinstance(row, dict):
        return False
    kinds: Dict[str, Any] = {"plant": str, "agent": str, "n": int, "run": int, "score": (int, float),
                             "seconds": (int, float)}
    if not all(isinstance(row.get(key), kind) and not isinstance(row.get(key), bool) for key, kind in kinds.items()):
        return False
    return row["plant"] in PLANTS and bool(np.isfinite(row["score"])) and bool(np.isfinite(row["seconds"]))


def _finished(path: Path, seed: int, max_iterations: int) -> Dict[Tuple[str, int, int], List[Dict[str, Any]]]:
    """Runs of an earlier study of the same seed and ``max_iterations``, by (plant, n, run): only
    runs stored whole (one valid row per agent of the plant, in order); others, and an unreadable
    or different file, give none (they are computed again)."""
    try:
        stored = json.loads(path.read_text())
        if not isinstance(stored, dict) or stored.get("seed") != seed or stored.get("max_iterations") != max_iterations:
            return {}
        rows = stored.get("rows")
        if not isinstance(rows, list):
            return {}
    except (OSError, ValueError):
        return {}
    runs: Dict[Tuple[str, int, int], List[Dict[str, Any]]] = {}
    for row in rows:
        if _valid_row(row):
            runs.setdefault((row["plant"], row["n"], row["run"]), []).append(dict(row))
    return {key: group for key, group in runs.items() if [r["agent"] for r in group] == _agents(key[0])}


def _count_list(values: Any, name: str) -> List[int]:
    items = [values] if isinstance(values, (int, np.integer)) else list(values)
    if not items or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 1 for v in items):
        raise ValueError(f"{name}: expected positive integers, got {values!r}")
    return [int(v) for v in items]


def run_batch(sizes: Sequence[int] = SMALL_SIZES, runs: int = 1, seed: int = 1, out: str = "results/batch",
              plants: Sequence[str] = ("car", "pendulum"), max_iterations: int = 20,
              progress: bool = True) -> Dict[str, Any]:
    """Run the study (see the module); returns ``{"rows", "summary_text", "path"}`` for the runs of
    this call. The results file keeps every whole run stored before under the same seed and
    ``max_iterations`` (this call's and others: another size, plant or run count), so a narrower
    or interrupted rerun loses nothing but the run in progress."""
    sizes_v = _count_list(sizes, "sizes")
    (runs_v,) = _count_list(runs, "runs")
    (max_iterations_v,) = _count_list(max_iterations, "max_iterations")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    for plant in plants:
        if plant not in PLANTS:
            raise ValueError(f"plants: expected names from {sorted(PLANTS)}, got {plant!r}")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    table = _finished(folder / "results.json", int(seed), max_iterations_v)  # every stored whole run
    reused = dict(table)
    rows: List[Dict[str, Any]] = []

    def keep(key: Tuple[str, int, int], run_rows: List[Dict[str, Any]]) -> None:
        rows.extend(run_rows)
        table[key] = run_rows
        everything = [row for k in sorted(table) for row in table[k]]
        # the whole table, each file replaced in one step: an interruption loses the current run only
        with replaced(os.fspath(folder / "results.json"), "w") as handle:
            handle.write(json.dumps({"seed": int(seed), "max_iterations": max_iterations_v, "rows": everything},
                                    indent=1))
        with replaced(os.fspath(folder / "summary.md"), "w") as handle:
            handle.write(_summary(everything) + "\n")

    for plant in plants:
        for n in sizes_v:
            for run in range(runs_v):
                key = (plant, n, run)
                stored = reused.get(key)
                keep(key, stored if stored is not None else _one(plant, n, run, int(seed), max_iterations_v))
                if progress:
                    print(f"{plant} n={n} run {run + 1}/{runs_v}{' (stored)' if stored else ''}: " + ", ".join(
                        f"{r['agent']} {r['score']:.3f}" for r in rows[-len(_agents(plant)):]), flush=True)
    return {"rows": rows, "summary_text": _summary(rows), "path": os.fspath(folder)}


def cli(args: Any) -> int:
    """``lspi study batch [--runs R] [--full] [--seed S] [--out DIR]``."""
    for option in ("config", "scheduler", "backend", "trials"):
        if getattr(args, option, None) is not None:
            raise ValueError(f"--{option}: not an option of the batch study (it runs in this process)")
    sizes = FULL_SIZES if args.full else SMALL_SIZES
    runs = args.runs or (5 if args.full else 1)
    started = time.perf_counter()
    result = run_batch(sizes, runs, seed=1 if args.seed is None else args.seed, out=args.out or "results/batch",
                       progress=not args.quiet)
    print()
    print(f"Batch baselines (LSPI, KLSPI) from {', '.join(str(n) for n in sizes)} uniformly drawn transitions, "
          f"{runs} run(s) each, {time.perf_counter() - started:.1f} s")
    print()
    print(result["summary_text"])
    print()
    print(f"results in {result['path']}")
    return 0
