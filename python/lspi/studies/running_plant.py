"""The running-plant study: the pendulum learnt on one continuous trajectory, never reset.

``lspi study running-plant`` compares, on the DC-motor pendulum with AOLSPI's Table 5 settings:

- ``reset-based``: the paper's procedure, trials of 150 steps from random states (33);
- ``running plant``: the same number of steps as one trajectory from the pendulum hanging at rest,
  Gaussian exploration on the greedy action, the envelope |alpha_dot| <= 10 pi guarded by a braking
  fallback (u = -0.5 alpha_dot, clipped), health checks with rollback;
- ``running plant, OU``: the same with Ornstein-Uhlenbeck exploration, and ``..., selected``: that,
  keeping the best policy on 20 validation starts (not S_0) every 10 trial-equivalents;
- ``PD alone`` and ``residual on PD``: a PD law u = -(4 alpha + 0.4 alpha_dot), clipped, and AOLSPI
  learning the residual on top of it on the running plant.

Each run is scored with (37) on a second instance of the plant (never the learning one) every
``eval_every`` trial-equivalents of 150 steps; a row per run and score goes to ``results.csv`` as
soon as the run ends, so a killed study keeps what it finished.
"""

from __future__ import annotations

import csv
import math
import os
import time
from typing import Any, Callable, Dict, List, Optional

import numpy as np

__all__ = ["run_running_plant", "PD_GAINS"]

STEPS_PER_TRIAL = 150
PD_GAINS = (4.0, 0.4)
ENVELOPE_SPEED = 10.0 * math.pi
VARIANTS = ("reset-based", "running plant", "running plant, OU", "running plant, OU, selected", "PD alone",
            "residual on PD")
# Exploration of each running variant: (kind, noise, noise_min, ou_theta). The Ornstein-Uhlenbeck
# setting was the best of 11 tried on 3-5 of the study's seeds (docs/results.md): noise correlated
# in time pumps energy into the pendulum, where independent draws mostly cancel.
EXPLORATION = {"running plant": ("gaussian", 3.0, 0.15, 0.15), "running plant, OU": ("ou", 3.0, 0.3, 0.5),
               "running plant, OU, selected": ("ou", 3.0, 0.3, 0.5), "residual on PD": ("gaussian", 1.0, 0.15, 0.15)}
# Variants that keep the best validated policy (lspi.Validation; never the score's S_0).
SELECTED = ("running plant, OU, selected", "residual on PD")


def _agent(seed: int) -> Any:
    from .. import Aolspi

    return Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), M=2, mu0=0.5, p_e=1.0, gamma=0.99, k_theta=5,
                  epsilon=0.95, epsilon_min=0.05, seed=seed, solver="sherman-morrison")


def pd_law(state: np.ndarray) -> float:
    """u = -(Kp alpha + Kd alpha_dot), clipped to the motor's [-3, 3] V."""
    return float(np.clip(-(PD_GAINS[0] * state[0] + PD_GAINS[1] * state[1]), -3.0, 3.0))


def brake(state: np.ndarray) -> float:
    """The fallback: damps the speed whatever the angle."""
    return float(np.clip(-0.5 * state[1], -3.0, 3.0))


class _Scorer:
    """Score (37) of a policy on a second plant instance."""

    def __init__(self, backend: str) -> None:
        from ..tasks import make_environment

        env: Any = make_environment("pendulum_swingup", backend=backend)
        self.env = env
        self.states = np.asarray(env.task.score_states)
        self.steps = int(env.task.score_steps)

    def agent(self, agent: Any) -> float:
        from ..tasks import score

        return float(score(agent, self.env))

    def controller(self, policy: Callable[[Any], float]) -> float:
        from ..running import controller_return

        return controller_return(self.env, policy, self.states, self.steps)


def _running(variant: str, agent: Any, backend: str, steps: int, baseline: Optional[Callable[[np.ndarray], float]],
             scorer: _Scorer, eval_every: int, curve: List[float]) -> Dict[str, Any]:
    from ..health import Validation
    from ..running import RunningPlantLearner
    from ..tasks import make_environment

    env = make_environment("pendulum_swingup", backend=backend)
    validation = None
    if variant in SELECTED:
        # The best validated controller is kept (for the residual, the PD law itself to begin with),
        # on 20 starts drawn from S_p with their own seed, not the score's S_0, on a third plant instance.
        starts = np.random.default_rng(12345).uniform([-math.pi, -15 * math.pi], [math.pi, 15 * math.pi], (20, 2))
        validation = Validation(make_environment("pendulum_swingup", backend=backend), starts, 50, every=eval_every)
    kind, noise, noise_min, ou_theta = EXPLORATION[variant]
    learner = RunningPlantLearner(
        agent, env, horizon=steps, exploration=kind, noise=noise, noise_min=noise_min, ou_theta=ou_theta,
        envelope=([-math.inf, -ENVELOPE_SPEED], [math.inf, ENVELOPE_SPEED]), fallback=brake,
        baseline=baseline, initial_state=[-math.pi, 0.0], validation=validation)

    def every_trial(run: Any, record: Dict[str, Any]) -> None:
        if record["segment"] % eval_every == 0:
            # The controller as it is now; with validation, what learn() would hand over if it ended here.
            curve.append(scorer.agent(agent) if baseline is None else scorer.controller(learner.action))

    learner.learn(steps, segment=STEPS_PER_TRIAL, callback=every_trial)
    learner.select_best()  # the selected variants hand over the best validated policy (no-op otherwise)
    history = learner.history
    return {"violations": sum(h["violations"] for h in history),
            "fallback_steps": sum(h["fallback_steps"] for h in history),
            "rollbacks": sum(1 for h in history if h["rolled_back"]), "stopped": learner.stopped or "",
            "final": scorer.agent(agent) if baseline is None else scorer.controller(learner.action)}


def run_running_plant(runs: int = 3, trials: int = 100, seed: int = 1, out: str = "results/running-plant",
                      backend: str = "native", eval_every: int = 10, progress: bool = True) -> Dict[str, Any]:
    """Run the study; returns the rows and a summary table (text). See the module docstring."""
    for name, value in (("runs", runs), ("trials", trials), ("eval_every", eval_every)):
        if not isinstance(value, int) or value < 1:
            raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "results.csv")
    fields = ["variant", "run", "seed", "trials", "score", "violations", "fallback_steps", "rollbacks",
              "dictionary_size", "trials_to_reset_level", "learn_seconds", "stopped", "curve"]
    scorer = _Scorer(backend)
    rows: List[Dict[str, Any]] = []
    steps = trials * STEPS_PER_TRIAL
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        pd_score = scorer.controller(pd_law)
        for variant in VARIANTS:
            for k in range(runs):
                run_seed = int(np.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, np.uint64)[0])
                row: Dict[str, Any] = {"variant": variant, "run": k + 1, "seed": run_seed, "trials": trials,
                                       "violations": "", "fallback_steps": "", "rollbacks": "", "stopped": "",
                                       "dictionary_size": "", "trials_to_reset_level": "", "curve": ""}
                started = time.perf_counter()
                curve: List[float] = []
                if variant == "PD alone":
                    if k > 0:
                        continue
                    row["score"] = pd_score
                else:
                    agent = _agent(run_seed)
                    if variant == "reset-based":
                        from ..tasks import make_environment

                        env = make_environment("pendulum_swingup", backend=backend)
                        agent.learn(env, trials, STEPS_PER_TRIAL, callback=lambda a, rec: (
                            curve.append(scorer.agent(a)) if rec["trial"] % eval_every == 0 else None))
                        row["score"] = scorer.agent(agent)
                    else:
                        outcome = _running(variant, agent, backend, steps,
                                           pd_law if variant == "residual on PD" else None, scorer, eval_every, curve)
                        row["score"] = outcome.pop("final")
                        row.update(outcome)
                    row["dictionary_size"] = agent.dictionary_size
                row["learn_seconds"] = round(time.perf_counter() - started, 3)
                row["curve"] = " ".join(f"{c:.2f}" for c in curve)
                rows.append(row)
                writer.writerow(row)
                handle.flush()
                if progress:
                    print(f"  {variant:15s} run {k + 1}: score {row['score']:.1f}", flush=True)
        # Trials until a curve first reaches the reset-based mean final score.
        reset_level = float(np.mean([r["score"] for r in rows if r["variant"] == "reset-based"]))
        for r in rows:
            curve_values = [float(c) for c in str(r["curve"]).split()]
            reached = [i for i, c in enumerate(curve_values) if c >= reset_level]
            r["trials_to_reset_level"] = (reached[0] + 1) * eval_every if reached else ""
    with open(path, "w", newline="") as handle:  # rewritten with trials_to_reset_level filled in
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    return {"rows": rows, "path": path, "summary_text": summarise(rows, runs, trials)}


def summarise(rows: List[Dict[str, Any]], runs: int, trials: int) -> str:
    """One line per variant: mean score ± 95 % CI (t-free normal approximation), violations, ..."""
    lines = [f"{'variant':28s} {'runs':>4s} {'score (37)':>18s} {'violations':>10s} {'fallback steps':>14s} "
             f"{'rollbacks':>9s} {'|D|':>6s} {'trials to reset-based level':>28s}"]
    for variant in VARIANTS:
        group = [r for r in rows if r["variant"] == variant]
        if not group:
            continue
        scores = np.array([float(r["score"]) for r in group])
        ci = 1.96 * scores.std(ddof=1) / math.sqrt(len(scores)) if len(scores) > 1 else 0.0

        def total(key: str) -> str:
            values = [r[key] for r in group if r[key] != ""]
            return str(int(sum(values))) if values else "-"

        sizes = [r["dictionary_size"] for r in group if r["dictionary_size"] != ""]
        reach = [r["trials_to_reset_level"] for r in group if r["trials_to_reset_level"] != ""]
        has_curve = any(str(r["curve"]).strip() for r in group)
        reach_text = (f"{np.median(reach):.0f} (median, {len(reach)}/{len(group)} runs)" if reach else
                      f"not reached in {trials}" if has_curve else "-")
        lines.append(f"{variant:28s} {len(group):4d} {scores.mean():10.1f} ± {ci:5.1f} {total('violations'):>10s} "
                     f"{total('fallback_steps'):>14s} {total('rollbacks'):>9s} "
                     f"{(np.mean(sizes) if sizes else float('nan')):6.1f} {reach_text:>28s}")
    return "\n".join(lines)
