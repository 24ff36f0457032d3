"""The two-link arm study (issue 14): vector-action AOLSPI against the paper's parallel instances.

``lspi study arm`` learns the two-link planar arm's task (docs/two_link_arm.md: stabilise both
joints at rest from the task's initial box, reward ``-x^T diag(1, 0.05, 1, 0.05) x``, two torques
in [-1.5, 1.5] x [-1, 1] N m, discount 0.98) online from the FMU on the native host, with

- **AOLSPI with vector actions** (:class:`lspi.VectorAolspi`): one state-kernel dictionary times a
  total-degree-2 Chebyshev basis over the torque box (6 terms; its greedy action is exact), and
- **the paper's parallel instances** (:class:`lspi.ParallelInstances`): one scalar AOLSPI per
  torque, each learning from (s, tau_i, r, s') with the shared reward,

both with the same kernel widths, sparsification and exploration (:data:`AGENT_SETTINGS`). Each
run's greedy policy is scored by the task's score (the discounted 100-step return averaged over its
15 score starts), and the table gives the issue's normalised score
(score - zero-torque score) / (reference score - zero-torque score), the reference being the
computed-torque PD law of :mod:`lspi.two_link_arm`, with 95 % confidence intervals (Student t).

A row per run goes to ``results.csv`` as soon as the run ends; the same command with the same size
and seeds keeps the finished rows and runs the rest.
"""

from __future__ import annotations

import csv
import math
import os
import time
from typing import Any, Dict, List, Tuple

import numpy as np

from .._atomic import replaced
from .results import mean_ci

__all__ = ["run_arm", "AGENT_SETTINGS", "VECTOR", "PARALLEL"]

#: The agents' settings (both variants): kernel widths 0.25 of the task's state box (lspi.widths),
#: coherence mu0 = 0.5, the torques' Chebyshev degree M = 2, epsilon from 0.5 to 0.05 over each
#: trial (the paper's schedule (33)), 600 trials of 100 steps. Chosen for the vector agent on seeds
#: 101-103, which the study does not use (its seeds come from SeedSequence(seed)): width 0.25 or
#: 0.15 x mu0 0.5 or 0.7 x 200 or 600 trials; 0.25 / 0.5 / 600 scored 0.93, 1.03 and 1.04 there
#: (docs/two_link_arm.md). The parallel instances take the same settings, untuned.
AGENT_SETTINGS: Dict[str, Any] = {"width": 0.25, "M": 2, "mu0": 0.5, "p_e": 1.0, "k_theta": 5, "epsilon": 0.5,
                                  "epsilon_min": 0.05, "solver": "sherman-morrison"}
VECTOR, PARALLEL = "AOLSPI, vector actions (total degree 2)", "2 x AOLSPI in parallel (the paper's baseline)"
ZERO, REFERENCE = "zero torque", "computed-torque PD (reference)"
_FIELDS = ["variant", "run", "seed", "backend", "trials", "steps_per_trial", "score", "normalised",
           "dictionary_size", "learn_seconds"]


def _box(task: Any) -> Tuple[np.ndarray, np.ndarray]:
    return np.asarray(task.state_low(), dtype=np.float64), np.asarray(task.state_high(), dtype=np.float64)


def make_agent(variant: str, task: Any, seed: int) -> Any:
    """The variant's agent for ``task`` with :data:`AGENT_SETTINGS` and ``seed``."""
    from .. import Aolspi, ParallelInstances, VectorAolspi

    s = AGENT_SETTINGS
    common = dict(state_box=_box(task), width=s["width"], M=s["M"], mu0=s["mu0"], p_e=s["p_e"],
                  gamma=float(task.score_discount), k_theta=s["k_theta"], epsilon=s["epsilon"],
                  epsilon_min=s["epsilon_min"], solver=s["solver"])
    low, high = np.asarray(task.action_low()), np.asarray(task.action_high())
    if variant == VECTOR:
        return VectorAolspi(action_low=low, action_high=high, basis="total_degree", seed=seed, **common)
    if variant == PARALLEL:
        return ParallelInstances([Aolspi(action_range=(float(low[i]), float(high[i])), seed=seed + i, **common)
                                  for i in range(len(low))])
    raise ValueError(f"variant: expected {VECTOR!r} or {PARALLEL!r}, got {variant!r}")


def _finished(path: str, trials: int, steps_per_trial: int, seeds: Dict[int, int], backend: str
              ) -> Tuple[Dict[Tuple[str, int], Dict[str, Any]], List[Dict[str, Any]]]:
    """Rows of an earlier run of the same size, seeds and plant host, by variant and run, and the
    file's other rows (kept in the file, not shown); an unreadable file: none."""
    kept: Dict[Tuple[str, int], Dict[str, Any]] = {}
    others: List[Dict[str, Any]] = []
    try:
        with open(path, newline="") as handle:
            reader = csv.DictReader(handle)
            if reader.fieldnames != _FIELDS:
                return {}, []
            for row in reader:
                learnt = row["variant"] in (VECTOR, PARALLEL)
                if (int(row["trials"]) == trials and int(row["steps_per_trial"]) == steps_per_trial
                        and row["backend"] == backend
                        and (not learnt or seeds.get(int(row["run"])) == int(row["seed"]))):
                    float(row["score"])  # a malformed row is not kept
                    kept[(row["variant"], int(row["run"]))] = dict(row)
                else:
                    others.append(dict(row))
    except (OSError, ValueError, KeyError, csv.Error):
        return {}, []
    return kept, others


def run_arm(runs: int = 5, trials: int = 600, steps_per_trial: int = 100, seed: int = 1,
            out: str = "results/arm", backend: str = "native", progress: bool = True) -> Dict[str, Any]:
    """Run the study (module docstring); returns the rows, the csv's path and the summary (markdown)."""
    from ..two_link_arm import computed_torque_pd, make_arm_environment, normalised_score, score_policy, zero_torque

    for name, count in (("runs", runs), ("trials", trials), ("steps_per_trial", steps_per_trial)):
        if not isinstance(count, int) or isinstance(count, bool) or count < 1:
            raise ValueError(f"{name}: expected a positive integer, got {count!r}")
    if backend not in ("native", "fmpy"):
        raise ValueError(f"backend: expected 'native' or 'fmpy', got {backend!r}")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "results.csv")
    seeds = {k + 1: int(np.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, np.uint32)[0])
             for k in range(runs)}
    finished, others = _finished(path, trials, steps_per_trial, seeds, backend)
    judge: Any = make_arm_environment(backend)  # never the learning instance
    zero = score_policy(judge, zero_torque)
    reference = score_policy(judge, computed_torque_pd())
    rows: List[Dict[str, Any]] = []

    def keep(row: Dict[str, Any]) -> None:
        rows.append(row)
        with replaced(path, "w") as handle:  # the whole table so far, replaced in one step
            writer = csv.DictWriter(handle, fieldnames=_FIELDS)
            writer.writeheader()
            writer.writerows(others + rows)

    for name, fixed in ((ZERO, zero), (REFERENCE, reference)):
        keep({"variant": name, "run": 1, "seed": 0, "backend": backend, "trials": trials,
              "steps_per_trial": steps_per_trial,
              "score": round(fixed, 6), "normalised": round(normalised_score(fixed, zero, reference), 6),
              "dictionary_size": "", "learn_seconds": ""})
    for variant in (VECTOR, PARALLEL):
        for k in range(runs):
            if (variant, k + 1) in finished:
                keep(finished[(variant, k + 1)])
                continue
            env: Any = make_arm_environment(backend)
            agent = make_agent(variant, env.task, seeds[k + 1])
            started = time.perf_counter()
            agent.learn(env, trials, steps_per_trial)
            seconds = time.perf_counter() - started
            value = score_policy(judge, agent.greedy)
            size = (agent.dictionary_size if hasattr(agent, "dictionary_size")
                    else sum(a.dictionary_size for a in agent.agents))
            row = {"variant": variant, "run": k + 1, "seed": seeds[k + 1], "backend": backend, "trials": trials,
                   "steps_per_trial": steps_per_trial, "score": round(value, 6),
                   "normalised": round(normalised_score(value, zero, reference), 6), "dictionary_size": size,
                   "learn_seconds": round(seconds, 2)}
            keep(row)
            if progress:
                print(f"  {variant} run {k + 1}: score {value:.3f}, normalised {row['normalised']:.3f}, "
                      f"|D| {size}, {seconds:.1f} s", flush=True)
    return {"rows": rows, "path": path, "summary_text": summarise(rows), "zero": zero, "reference": reference}


def _mean_ci_text(values: List[float]) -> str:
    if not values:
        return "-"
    mean, half = mean_ci(values)
    return f"{mean:.3f}" if math.isnan(half) else f"{mean:.3f} ± {half:.3f}"


def summarise(rows: List[Dict[str, Any]]) -> str:
    """A markdown table: per variant, the runs, the score and the normalised score (mean ± 95 % CI),
    the dictionary size and the learning time."""
    lines = ["| variant | runs | score | normalised score | dictionary size | learning [s] |",
             "|---|---|---|---|---|---|"]
    for variant in dict.fromkeys(r["variant"] for r in rows):
        group = [r for r in rows if r["variant"] == variant]

        def values(key: str) -> List[float]:
            return [float(r[key]) for r in group if r[key] != ""]

        lines.append(f"| {variant} | {len(group)} | {_mean_ci_text(values('score'))} | "
                     f"{_mean_ci_text(values('normalised'))} | {_mean_ci_text(values('dictionary_size'))} | "
                     f"{_mean_ci_text(values('learn_seconds'))} |")
    return "\n".join(lines)


def cli(args: Any) -> int:
    """``lspi study arm [--runs R] [--full] [--trials T] [--seed S] [--out DIR] [--backend B]``."""
    for option in ("config", "scheduler"):
        if getattr(args, option, None) is not None:
            raise ValueError(f"--{option}: not an option of the arm study (it runs in this process)")
    if getattr(args, "swingup", False):
        raise ValueError("--swingup: an option of the cart-pole study only")
    runs = args.runs or (20 if args.full else 5)
    trials = args.trials or 600
    started = time.perf_counter()
    result = run_arm(runs=runs, trials=trials, seed=1 if args.seed is None else args.seed,
                     out=args.out or "results/arm", backend=args.backend or "native", progress=not args.quiet)
    print()
    print(f"Two-link arm (issue 14): {runs} runs per variant, {trials} trials of 100 steps, "
          f"{time.perf_counter() - started:.1f} s; normalised score = (score - zero torque) / "
          f"(reference - zero torque) = (score - {result['zero']:.3f}) / {result['reference'] - result['zero']:.3f}")
    print()
    print(result["summary_text"])
    print()
    print(f"results in {result['path']}")
    return 0
