"""The widths study: hand-set kernel widths against the population that sets them itself.

``lspi study widths`` runs, on each panel plant, AOLSPI built with ``Aolspi.from_env(env, width=w)``
for the relative widths of :data:`GRID` (the curve a user would otherwise search by hand), and
the automatic agent ``WidthPopulation.from_env(env)`` (:mod:`lspi.population`). Only the task or
env is passed; every other setting is the library's default (mu0 = 0.5, M = 2 for continuous
actions, epsilon 0.95 -> 0.05 per trial), with the Sherman-Morrison solver.

Scores: the pendulum's (37) and the car's (35) on their S_0; CartPole-v1's mean greedy episode
length over 10 fixed evaluation seeds (its validation episodes draw other seeds). Normalised per
plant as (score - reference) / (best grid width's mean - reference), the reference being the
zero action on the pendulum and a uniformly random policy on the car and CartPole.

Each run's row goes to ``results.csv`` as soon as it ends, so a killed study keeps what it
finished; ``summary.md`` and ``widths.png`` are written at the end.
"""

from __future__ import annotations

import csv
import math
import multiprocessing
import os
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["run_widths", "GRID", "PLANTS"]

#: Relative widths of the hand-set grid (issue 10).
GRID: Tuple[float, ...] = (0.02, 0.05, 0.1, 0.2, 0.4)
AUTOMATIC = "automatic"
#: plant -> (trials, steps per trial) of a run (``--full``); the small default runs fewer runs, and
#: fewer trials where the narrowest width is slow (SMALL_TRIALS).
PLANTS: Dict[str, Tuple[int, int]] = {"pendulum": (150, 150), "car": (75, 20), "cartpole": (300, 500)}
SMALL_TRIALS: Dict[str, int] = {"pendulum": 40, "car": 75, "cartpole": 100}
CARTPOLE_EVAL_SEEDS = tuple(range(10_000, 10_010))


def _env(plant: str) -> Any:
    if plant == "cartpole":
        import gymnasium

        return gymnasium.make("CartPole-v1")
    from ..tasks import make_environment

    return make_environment("pendulum_swingup" if plant == "pendulum" else "car_on_hill")


def _rollout_score(plant: str, env: Any, policy: Any) -> float:
    """The plant's score of ``policy(state) -> action`` (see the module docstring)."""
    if plant == "cartpole":
        lengths = []
        for seed in CARTPOLE_EVAL_SEEDS:
            obs, _ = env.reset(seed=seed)
            n = 0
            while True:
                obs, _, terminated, truncated, _ = env.step(int(round(policy(obs))))
                n += 1
                if terminated or truncated:
                    break
            lengths.append(n)
        return float(np.mean(lengths))
    from ..running import controller_return

    task = env.task
    return controller_return(env, lambda state: float(policy(state)), np.asarray(task.score_states),
                             int(task.score_steps), task.score_discount, task.score_discounts_first_reward)


def _reference(plant: str) -> float:
    """Score of the zero action (pendulum) or of a uniformly random policy (car, CartPole)."""
    env = _env(plant)
    if plant == "pendulum":
        return _rollout_score(plant, env, lambda s: 0.0)
    rng = np.random.default_rng(0)
    values = (-4.0, 4.0) if plant == "car" else (0, 1)
    return float(np.mean([_rollout_score(plant, env, lambda s: values[int(rng.integers(2))]) for _ in range(20)]))


def _one_run(job: Tuple[str, str, int, int, int]) -> Dict[str, Any]:
    from .. import Aolspi, WidthPopulation

    plant, variant, run, seed, trials = job
    steps = PLANTS[plant][1]
    env = _env(plant)
    started = time.perf_counter()
    if variant == AUTOMATIC:
        agent: Any = WidthPopulation.from_env(env, seed=seed, solver="sherman-morrison")
    else:
        agent = Aolspi.from_env(env, width=float(variant), seed=seed, solver="sherman-morrison")
    agent.learn(env, trials, steps)
    seconds = time.perf_counter() - started
    policy = agent.policy if variant == AUTOMATIC else agent
    score = _rollout_score(plant, _env(plant), policy.greedy)
    return {"plant": plant, "variant": variant, "run": run, "seed": seed, "trials": trials, "score": score,
            "dictionary_size": policy.dictionary_size,
            "selected_width": agent.widths[agent.selected] if variant == AUTOMATIC else float(variant),
            "learn_seconds": round(seconds, 3), "steps": int(agent.steps)}


def run_widths(runs: Dict[str, int], seed: int = 1, out: str = "results/widths", workers: Optional[int] = None,
               plants: Sequence[str] = tuple(PLANTS), progress: bool = True,
               trials: Optional[Dict[str, int]] = None) -> Dict[str, Any]:
    """Run the study; ``runs`` maps each plant to its number of runs per variant, ``trials``
    (optional) to its number of trials (default :data:`PLANTS`). Rows of ``out/results.csv`` with
    the same plant, variant, run, seed and trials are reused: a killed study continues where it
    stopped."""
    for plant in plants:
        if plant not in PLANTS:
            raise ValueError(f"plants: expected some of {sorted(PLANTS)}, got {plant!r}")
        if not isinstance(runs.get(plant), int) or runs[plant] < 1:
            raise ValueError(f"runs: expected a positive integer for {plant}, got {runs.get(plant)!r}")
    trials = dict(trials or {})
    for plant, count in trials.items():
        if plant not in PLANTS or not isinstance(count, int) or count < 1:
            raise ValueError(f"trials: expected a positive number of trials per plant, got {plant!r}: {count!r}")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "results.csv")
    fields = ["plant", "variant", "run", "seed", "trials", "score", "dictionary_size", "selected_width",
              "learn_seconds", "steps"]
    jobs = []
    for plant in plants:
        plant_trials = trials.get(plant, PLANTS[plant][0])
        for k in range(runs[plant]):
            run_seed = int(np.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, np.uint32)[0])
            jobs += [(plant, variant, k + 1, run_seed, plant_trials) for variant in [str(w) for w in GRID] + [AUTOMATIC]]
    rows = _stored_rows(path, fields)
    done = {(r["plant"], r["variant"], r["run"], r["seed"], r["trials"]) for r in rows}
    wanted = set(jobs)
    rows = [r for r in rows if (r["plant"], r["variant"], r["run"], r["seed"], r["trials"]) in wanted]
    todo = [j for j in jobs if j not in done]
    # The slowest runs (the narrowest width, with the largest dictionaries) first, for a good packing.
    todo.sort(key=lambda j: (j[1] != "0.02", j[0] != "pendulum"))
    workers = workers or os.cpu_count() or 1
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)  # the reused rows first, then each new one as soon as it ends
        handle.flush()
        if workers == 1:
            results: Any = map(_one_run, todo)
            pool = None
        else:
            pool = multiprocessing.get_context("spawn").Pool(workers)
            results = pool.imap_unordered(_one_run, todo)
        try:
            for row in results:
                rows.append(row)
                writer.writerow(row)
                handle.flush()
                if progress:
                    print(f"  {row['plant']:9s} {row['variant']:9s} run {row['run']}: score {row['score']:.3f} "
                          f"({row['learn_seconds']:.1f} s)", flush=True)
        finally:
            if pool is not None:
                pool.terminate()
    references = {plant: _reference(plant) for plant in plants}
    summary = summarise(rows, references)
    with open(os.path.join(out, "summary.md"), "w") as handle:
        handle.write(summary + "\n")
    figure = _plot(rows, references, out)
    return {"rows": rows, "path": path, "summary_text": summary, "references": references, "figure": figure,
            "reused": len(rows) - len(todo), "computed": len(todo)}


def _stored_rows(path: str, fields: List[str]) -> List[Dict[str, Any]]:
    """The rows of an earlier run of the study (none if there is no readable file)."""
    if not os.path.exists(path):
        return []
    rows = []
    with open(path, newline="") as handle:
        for raw in csv.DictReader(handle):
            try:
                rows.append({"plant": raw["plant"], "variant": raw["variant"], "run": int(raw["run"]),
                             "seed": int(raw["seed"]), "trials": int(raw["trials"]), "score": float(raw["score"]),
                             "dictionary_size": int(raw["dictionary_size"]),
                             "selected_width": float(raw["selected_width"]),
                             "learn_seconds": float(raw["learn_seconds"]), "steps": int(raw["steps"])})
            except (KeyError, TypeError, ValueError):
                continue  # a row cut short by a kill: recomputed
    return rows


def _mean_ci(values: Sequence[float]) -> Tuple[float, float]:
    v = np.asarray(values, dtype=np.float64)
    return float(v.mean()), (1.96 * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else 0.0)


def summarise(rows: List[Dict[str, Any]], references: Dict[str, float]) -> str:
    """A markdown table per plant: mean score ± 95 % CI, normalised score, |D|, learning time."""
    lines = []
    for plant in references:
        group = [r for r in rows if r["plant"] == plant]
        if not group:
            continue
        means = {w: _mean_ci([r["score"] for r in group if r["variant"] == str(w)])[0] for w in GRID
                 if any(r["variant"] == str(w) for r in group)}
        best = max(means.values())
        span = best - references[plant]
        n = len([r for r in group if r["variant"] == AUTOMATIC])
        lines += [f"**{plant}** ({n} runs per variant, {group[0]['trials']} trials x {PLANTS[plant][1]} steps; "
                  f"reference {references[plant]:.3f})", "",
                  "| width | score ± 95 % CI | normalised | final \\|D\\| | learn s/run |", "|---|---|---|---|---|"]
        for variant in [str(w) for w in GRID] + [AUTOMATIC]:
            sel = [r for r in group if r["variant"] == variant]
            if not sel:
                continue
            mean, ci = _mean_ci([r["score"] for r in sel])
            norm = (mean - references[plant]) / span if span > 0 else float("nan")
            label = variant
            if variant == AUTOMATIC:
                chosen = sorted({float(r["selected_width"]) for r in sel})
                label = f"automatic (selected {', '.join(f'{c:g}' for c in chosen)})"
            extra = ""
            if plant == "cartpole":
                extra = f", {sum(1 for r in sel if r['score'] >= 500)}/{len(sel)} hold 500"
            lines.append(f"| {label} | {mean:.3f} ± {ci:.3f}{extra} | {norm:.2f} | "
                         f"{np.mean([r['dictionary_size'] for r in sel]):.0f} | "
                         f"{np.mean([r['learn_seconds'] for r in sel]):.2f} |")
        lines.append("")
    return "\n".join(lines).rstrip()


def _plot(rows: List[Dict[str, Any]], references: Dict[str, float], out: str) -> Optional[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # figures are optional
        return None
    plants = [p for p in references if any(r["plant"] == p for r in rows)]
    fig, axes = plt.subplots(1, len(plants), figsize=(4.2 * len(plants), 3.4), squeeze=False)
    for ax, plant in zip(axes[0], plants):
        group = [r for r in rows if r["plant"] == plant]
        stats = [_mean_ci([r["score"] for r in group if r["variant"] == str(w)]) for w in GRID]
        ax.errorbar(GRID, [m for m, _ in stats], yerr=[c for _, c in stats], marker="o", capsize=3,
                    label="hand-set width")
        auto = [r["score"] for r in group if r["variant"] == AUTOMATIC]
        if auto:
            mean, ci = _mean_ci(auto)
            ax.axhline(mean, color="C3", label="automatic (population)")
            ax.axhspan(mean - ci, mean + ci, color="C3", alpha=0.15)
        ax.axhline(references[plant], color="grey", ls=":", label="reference policy")
        ax.set_xscale("log")
        ax.minorticks_off()
        ax.set_xticks(GRID)
        ax.set_xticklabels([f"{w:g}" for w in GRID])
        ax.set_xlabel("relative kernel width")
        ax.set_title(plant)
    axes[0][0].set_ylabel("final score")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out, "widths.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
