"""Cost of starting an episode from a start seen before: the reset path against the snapshot path
(FMI 2.0 ``canGetAndSetFMUstate``), in both hosts, measured in the same run.

The FMU is tests/fmus/pendulum_fmu_state (the shipped pendulum declaring canGetAndSetFMUstate,
built here with tests/python/fmu_builder.py). Each row cycles over the 35 starts of the pendulum's
greedy evaluation (paper section 4.2), as the evaluation does, after a warm-up that gives every start
its snapshot:

``native_reset``      ``FmuSimulator.set_state`` with ``fmu_state_resets = False``: fmi2Reset, the
                      start values, fmi2SetupExperiment, fmi2Enter/ExitInitializationMode;
``native_snapshot``   the same with ``fmu_state_resets = True``: one fmi2SetFMUstate;
``native_eval_*``     a whole greedy evaluation (``lspi.tasks.score`` of an untrained Aolspi, 35
                      starts x 50 steps in the C++ loop) on each path, per start;
``FmuPlant_reset``    :meth:`lspi.plants.FmuPlant.reset` with ``fmu_state_resets=False``;
``FmuPlant_snapshot`` the same with snapshots (one fmi2SetFMUstate and one fmi2GetReal).

There is no target and no NumPy reference for a reset (NumPy does not run FMUs): the reference of
the snapshot path is the reset path, in the same run; the ratio chooses the default.

Usage::

    python bench/fmu_reset.py [--cycles 400] [--repeats 7] [--out bench-results/fmu_reset.json]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import tempfile
from typing import Callable, Dict, List

import numpy as np

import lspi
from lspi.plants import FmuPlant
from lspi.plants.native import native_simulator
from lspi.tasks import make_environment, score

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from report import time_per_unit, write_report  # noqa: E402  (bench/report.py)

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUTPUTS = ("alpha", "alpha_dot")
STARTS = ("alpha0", "alpha_dot0")


def _fmu(folder: str) -> pathlib.Path:
    sys.path.insert(0, str(ROOT / "tests" / "python"))
    try:
        from fmu_builder import build_fmu
    finally:
        sys.path.pop(0)
    return build_fmu("pendulum_fmu_state", pathlib.Path(folder))


def _per_call(run: Callable[[], int], repeats: int) -> List[float]:
    # two warm-ups: every start gets its snapshot on its second use
    return time_per_unit(run, repeats, warmups=2)


def bench_native(fmu: pathlib.Path, starts: np.ndarray, cycles: int, repeats: int, snapshots: bool) -> List[float]:
    sim = native_simulator(fmu, "u", OUTPUTS, STARTS)
    sim.fmu_state_resets = snapshots
    rows = [np.ascontiguousarray(s) for s in starts]

    def run() -> int:
        for _ in range(cycles):
            for s in rows:
                sim.set_state(s)
        return cycles * len(rows)

    out = _per_call(run, repeats)
    assert sim.fmu_state_snapshots == (len(rows) if snapshots else 0)
    sim.close()
    return out


def bench_native_eval(fmu: pathlib.Path, evaluations: int, repeats: int, snapshots: bool) -> List[float]:
    env = make_environment("pendulum_swingup", fmu=fmu)
    env.simulator.fmu_state_resets = snapshots
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=1)
    n = len(np.asarray(env.task.score_states))

    def run() -> int:
        for _ in range(evaluations):
            score(agent, env)
        return evaluations * n

    return _per_call(run, repeats)


def bench_fmuplant(fmu: pathlib.Path, starts: np.ndarray, cycles: int, repeats: int, snapshots: bool) -> List[float]:
    plant = FmuPlant(fmu, ["u"], OUTPUTS, fmu_state_resets=snapshots)
    rows = [dict(zip(STARTS, map(float, s))) for s in starts]

    def run() -> int:
        for _ in range(cycles):
            for s in rows:
                plant.reset(s)
        return cycles * len(rows)

    out = _per_call(run, repeats)
    assert plant.fmu_state_snapshots == (len(rows) if snapshots else 0)
    plant.close()
    return out


def main(argv: List[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cycles", type=int, default=400, help="passes over the 35 starts per native repeat")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", default="bench-results/fmu_reset.json")
    args = parser.parse_args(argv)
    folder = tempfile.mkdtemp(prefix="lspi_bench_reset_")
    fmu = _fmu(folder)
    starts = np.asarray(make_environment("pendulum_swingup").task.score_states)
    c, r = args.cycles, args.repeats
    plant_cycles = max(1, c // 20)
    paths: Dict[str, tuple] = {
        "native_reset": ("native host set_state, reset path", lambda: bench_native(fmu, starts, c, r, False), c),
        "native_snapshot": ("native host set_state, fmi2SetFMUstate", lambda: bench_native(fmu, starts, c, r, True), c),
        "native_eval_reset": ("greedy evaluation (50 steps) per start, reset path",
                              lambda: bench_native_eval(fmu, max(1, c // 40), r, False), max(1, c // 40)),
        "native_eval_snapshot": ("greedy evaluation (50 steps) per start, snapshots",
                                 lambda: bench_native_eval(fmu, max(1, c // 40), r, True), max(1, c // 40)),
        "FmuPlant_reset": ("FmuPlant.reset, reset path", lambda: bench_fmuplant(fmu, starts, plant_cycles, r, False),
                           plant_cycles),
        "FmuPlant_snapshot": ("FmuPlant.reset, fmi2SetFMUstate",
                              lambda: bench_fmuplant(fmu, starts, plant_cycles, r, True), plant_cycles),
    }
    results: Dict[str, Dict[str, object]] = {}
    print(f"{'path':<21} {'us/start (median)':>18} {'min':>8} {'max':>8}  {'cycles x repeats':>16}  description")
    for key, (label, fn, n) in paths.items():
        samples = fn()
        med = statistics.median(samples)
        results[key] = {"description": label, "us_per_start": med, "samples_us_per_start": samples,
                        "cycles_over_35_starts": n, "repeats": r}
        print(f"{key:<21} {med:18.3f} {min(samples):8.3f} {max(samples):8.3f}  {f'{n} x {r}':>16}  {label}")
    ratios = {name: results[f"{name}_reset"]["us_per_start"] / results[f"{name}_snapshot"]["us_per_start"]  # type: ignore[operator]
              for name in ("native", "native_eval", "FmuPlant")}
    for name, ratio in ratios.items():
        print(f"{name}: reset path / snapshot path = {ratio:.2f}")
    write_report(args.out, {"benchmark": "fmu_reset", "plant": "pendulum_fmu_state",
                            "unit": "microseconds per start (median)", "results": results,
                            "ratio_reset_over_snapshot": ratios})
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.exit(main())
