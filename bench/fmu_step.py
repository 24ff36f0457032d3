"""Cost of one pendulum step (FMI 2.0 setReal / doStep / getReal) through each way lspi can run it.

Paths, each timed over many steps of the shipped dc_motor_pendulum FMU, median of several repeats:

``fmpy``            fmpy's high-level FMU2Slave.setReal / doStep / getReal calls from Python;
``FmuPlant``        :meth:`lspi.plants.FmuPlant.step` (fmpy with preallocated low-level calls);
``native_py``       the native C++ host, one ``_core.Simulator.step`` binding call per step;
``native_loop``     the native host inside a C++ loop: a greedy ``_core.evaluate`` of an untrained
                    Aolspi (empty dictionary, so the greedy action costs next to nothing) through
                    ``TaskEnvironment(PendulumSwingup, FmuSimulator)``, divided by its steps. It
                    includes the task's reward and the loop, so it bounds the host step from above;
``FmuPlant_loop``   the same C++ loop on FmuPlant through a Python ``_core.Simulator`` (for scale);
``me_native_py``    the pendulum as a Model Exchange FMU (tests/fmus/pendulum_me, built here with
                    tests/python/fmu_builder.py) on the native ME host
                    (``_core.FmuModelExchangeSimulator``: RK4, 1 sub-step, a time event per step),
                    one binding call per step;
``me_native_loop``  the native ME host inside the C++ loop, as ``native_loop``;
``me_fmpy``         :class:`lspi.plants.fmi2_me_session.FmuModelExchangePlant`: fmpy's FMU2Model
                    stepped by the same RK4 in Python.

The ``me_cvode_*`` rows time the same three ME paths with ``solver="cvode"`` (rtol 1e-6, atol
1e-8, the defaults; natively Debian's SUNDIALS, through fmpy its own ``fmpy.sundials``). The
``stiff_*`` rows run the stiff pendulum (tests/fmus/pendulum_stiff_me, the motor's inductance
kept) in the C++ loop: with RK4 at the fewest sub-steps that stay stable (``--stiff-substeps``,
default 18: h R / L = 2.64 of RK4's 2.785; 17 diverge, measured) and with CVODE.

The ``fmi3_*`` rows time the same paths on the FMI 3.0 pendulum (tests/fmus/pendulum_fmi3, the
shipped pendulum's equations through plants/common/fmi3_cosim.c, built here with
tests/python/fmu_builder.py, or given with ``--fmi3-fmu``): ``fmi3_fmpy`` is fmpy's FMU3Slave
setFloat64 / doStep / getFloat64, ``fmi3_FmuPlant`` FmuPlant's Fmi3Session, ``fmi3_native_py`` and
``fmi3_native_loop`` the native FMI 3.0 host (``_core.Fmi3Simulator``).

Usage::

    python bench/fmu_step.py [--steps 20000] [--loop-steps 400000] [--repeats 7] [--out bench-results/fmu_step.json]
                             [--fmi3-fmu pendulum_fmi3.fmu]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import statistics
import sys
import tempfile
from typing import Dict, List

import numpy as np

import lspi
from lspi import _core
from lspi.plants import FmuPlant, path
from lspi.plants.native import native_simulator, pendulum_simulator

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from report import time_per_unit, write_report  # noqa: E402  (bench/report.py)

PENDULUM = "dc_motor_pendulum"
START = ("alpha0", "alpha_dot0")

#: What the project aims at (GUIDE 4): microseconds per step.
TARGETS = {"native_loop": 0.5, "fmpy": 5.0, "FmuPlant": 5.0,
           "fmi3_native_loop": 0.5, "fmi3_fmpy": 10.0, "fmi3_FmuPlant": 10.0,
           "me_native_loop": 1.0, "me_fmpy": 10.0}
ME_OUTPUTS = ("alpha", "alpha_dot")

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _test_fmu(name: str, wrapper: str, folder: str) -> pathlib.Path:
    """tests/fmus/NAME built into ``folder`` with the given wrapper (a test FMU: it is not installed
    with lspi; needs a C compiler and the source tree)."""
    sys.path.insert(0, str(ROOT / "tests" / "python"))
    try:
        from fmu_builder import build_fmu
    finally:
        sys.path.pop(0)
    return build_fmu(name, pathlib.Path(folder), wrapper=wrapper)


def _me_fmu(folder: str) -> pathlib.Path:
    """tests/fmus/pendulum_me, the pendulum as an FMI 2.0 Model Exchange FMU."""
    return _test_fmu("pendulum_me", "me", folder)


def build_fmi3_pendulum(folder: str) -> pathlib.Path:
    """tests/fmus/pendulum_fmi3 built with the FMI 3.0 wrapper."""
    return _test_fmu("pendulum_fmi3", "fmi3", folder)


def _inputs(n: int) -> List[float]:
    # Bang-bang-ish voltages that keep the pendulum moving (a constant input would settle it).
    return [3.0 if (k // 50) % 2 else -3.0 for k in range(n)]


def bench_fmpy(steps: int, repeats: int) -> List[float]:
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    fmu = str(path(PENDULUM))
    md = fmpy.read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    tmp = tempfile.mkdtemp(prefix="lspi_bench_fmpy_")
    try:
        fmpy.extract(fmu, tmp)
        slave = FMU2Slave(guid=md.guid, unzipDirectory=tmp, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="bench")
        slave.instantiate()
        h = float(md.defaultExperiment.stepSize)
        u_ref, out_ref = [vr["u"]], [vr["alpha"], vr["alpha_dot"]]
        inputs = _inputs(steps)

        def run() -> int:
            slave.reset()
            slave.setupExperiment(startTime=0.0)
            slave.setReal([vr["alpha0"], vr["alpha_dot0"]], [-3.14159, 0.0])
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            t = 0.0
            for u in inputs:
                slave.setReal(u_ref, [u])
                slave.doStep(t, h)
                slave.getReal(out_ref)
                t += h
            return steps

        result = time_per_unit(run, repeats)
        slave.terminate()
        slave.freeInstance()
        slave.freeLibrary()
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_fmi3_fmpy(fmu: pathlib.Path, steps: int, repeats: int) -> List[float]:
    import fmpy
    from fmpy.fmi3 import FMU3Slave

    md = fmpy.read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    tmp = tempfile.mkdtemp(prefix="lspi_bench_fmpy3_")
    try:
        fmpy.extract(str(fmu), tmp)
        slave = FMU3Slave(guid=md.guid, unzipDirectory=tmp, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="bench")
        slave.instantiate()
        h = float(md.defaultExperiment.stepSize)
        u_ref, out_ref = [vr["u"]], [vr["alpha"], vr["alpha_dot"]]
        inputs = _inputs(steps)

        def run() -> int:
            slave.reset()
            slave.setFloat64([vr["alpha0"], vr["alpha_dot0"]], [-3.14159, 0.0])
            slave.enterInitializationMode(startTime=0.0)
            slave.exitInitializationMode()
            t = 0.0
            for u in inputs:
                slave.setFloat64(u_ref, [u])
                slave.doStep(t, h)
                slave.getFloat64(out_ref)
                t += h
            return steps

        result = time_per_unit(run, repeats)
        slave.terminate()
        slave.freeInstance()
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_fmuplant(steps: int, repeats: int, fmu: pathlib.Path | None = None) -> List[float]:
    inputs = _inputs(steps)
    with FmuPlant(fmu or path(PENDULUM), inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        def run() -> int:
            plant.reset({"alpha0": -3.14159, "alpha_dot0": 0.0})
            step = plant.step
            for u in inputs:
                step(u)
            return steps

        return time_per_unit(run, repeats)


def _native(fmu: pathlib.Path | None) -> _core.Simulator:
    if fmu is None:
        return pendulum_simulator()
    return native_simulator(fmu, "u", ("alpha", "alpha_dot"), START)


def bench_native_py(steps: int, repeats: int, fmu: pathlib.Path | None = None) -> List[float]:
    inputs = _inputs(steps)
    with _native(fmu) as sim:  # type: ignore[attr-defined]
        start = np.array([-3.14159, 0.0])

        def run() -> int:
            sim.set_state(start)
            step = sim.step
            for u in inputs:
                step(u)
            return steps

        return time_per_unit(run, repeats)


class _PlantSimulator(_core.Simulator):
    """FmuPlant as a _core.Simulator (every step is a call back into Python)."""

    def __init__(self, plant: FmuPlant) -> None:
        super().__init__()
        self.plant = plant

    def state_dim(self) -> int:
        return 2

    def set_state(self, state) -> None:
        self.plant.reset({"alpha0": float(state[0]), "alpha_dot0": float(state[1])})

    def step(self, action: float) -> np.ndarray:
        return self.plant.step(float(action))


def _loop(simulator: _core.Simulator, total_steps: int, repeats: int) -> List[float]:
    task = _core.PendulumSwingup()
    env = _core.TaskEnvironment(task, simulator)
    agent = lspi.Aolspi([0.2, 50], action_range=(-3, 3), M=2, mu0=0.5, seed=1)  # untrained: |D| = 0
    # 5 episodes. score_states and evaluate are moving from one state per column to one per row
    # (together); take the first 5 along the axis of the 35 states, in the orientation the core has.
    full = np.asarray(task.score_states)
    axis = 0 if full.shape[1] == 2 and full.shape[0] != 2 else 1
    states = np.take(full, range(5), axis=axis)
    episodes = states.shape[axis]
    per_episode = max(1, total_steps // episodes)

    def run() -> int:
        _core.evaluate(agent._agent, env, states, per_episode)
        return per_episode * episodes

    return time_per_unit(run, repeats)


def bench_native_loop(steps: int, repeats: int, fmu: pathlib.Path | None = None) -> List[float]:
    with _native(fmu) as sim:  # type: ignore[attr-defined]
        return _loop(sim, steps, repeats)


def bench_fmuplant_loop(steps: int, repeats: int) -> List[float]:
    with FmuPlant(path(PENDULUM), inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        return _loop(_PlantSimulator(plant), steps, repeats)


def bench_me_native_py(fmu: pathlib.Path, steps: int, repeats: int, **solver: object) -> List[float]:
    from lspi.plants.native import NativeFmuModelExchangePlant

    inputs = _inputs(steps)
    with NativeFmuModelExchangePlant(fmu, "u", ME_OUTPUTS, (), **solver) as sim:  # type: ignore[arg-type]
        start = np.array([-3.14159, 0.0])

        def run() -> int:
            sim.set_state(start)
            step = sim.step
            for u in inputs:
                step(u)
            return steps

        return time_per_unit(run, repeats)


def bench_me_native_loop(fmu: pathlib.Path, steps: int, repeats: int, **solver: object) -> List[float]:
    from lspi.plants.native import NativeFmuModelExchangePlant

    with NativeFmuModelExchangePlant(fmu, "u", ME_OUTPUTS, (), **solver) as sim:  # type: ignore[arg-type]
        return _loop(sim, steps, repeats)


def bench_me_fmpy(fmu: pathlib.Path, steps: int, repeats: int, **solver: object) -> List[float]:
    from lspi.plants.fmi2_me_session import FmuModelExchangePlant

    inputs = _inputs(steps)
    with FmuModelExchangePlant(fmu, inputs=["u"], outputs=list(ME_OUTPUTS), **solver) as plant:  # type: ignore[arg-type]
        def run() -> int:
            plant.reset({"alpha": -3.14159, "alpha_dot": 0.0})
            step = plant.step
            for u in inputs:
                step(u)
            return steps

        return time_per_unit(run, repeats)


def main(argv: List[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per repeat of the Python-driven paths")
    parser.add_argument("--loop-steps", type=int, default=400000, help="steps per repeat of the C++ loop")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", default="bench-results/fmu_step.json")
    parser.add_argument("--stiff-substeps", type=int, default=18,
                        help="RK4 sub-steps per 5 ms for the stiff pendulum (the fewest that stay stable: 18)")
    parser.add_argument("--fmi3-fmu", default=None,
                        help="the FMI 3.0 pendulum (default: build tests/fmus/pendulum_fmi3 into a temporary folder)")
    args = parser.parse_args(argv)
    fmi3_dir = tempfile.mkdtemp(prefix="lspi_bench_fmi3_")
    try:
        fmi3 = pathlib.Path(args.fmi3_fmu) if args.fmi3_fmu else build_fmi3_pendulum(fmi3_dir)
        return _run(args, fmi3)
    finally:
        shutil.rmtree(fmi3_dir, ignore_errors=True)


def _run(args: argparse.Namespace, fmi3: pathlib.Path) -> int:
    paths = {
        "fmpy": ("fmpy FMU2Slave setReal/doStep/getReal (Python)", bench_fmpy, args.steps),
        "FmuPlant": ("lspi.plants.FmuPlant.step (Python)", bench_fmuplant, args.steps),
        "native_py": ("native host, _core.Simulator.step per call (Python)", bench_native_py, args.steps),
        "native_loop": ("native host in a C++ loop (_core.evaluate)", bench_native_loop, args.loop_steps),
        "FmuPlant_loop": ("FmuPlant in the C++ loop via a Python Simulator", bench_fmuplant_loop, args.steps),
        "fmi3_fmpy": ("FMI 3.0: fmpy FMU3Slave setFloat64/doStep/getFloat64 (Python)",
                      lambda n, r: bench_fmi3_fmpy(fmi3, n, r), args.steps),
        "fmi3_FmuPlant": ("FMI 3.0: lspi.plants.FmuPlant.step (Python)",
                          lambda n, r: bench_fmuplant(n, r, fmi3), args.steps),
        "fmi3_native_py": ("FMI 3.0: native host, _core.Simulator.step per call (Python)",
                           lambda n, r: bench_native_py(n, r, fmi3), args.steps),
        "fmi3_native_loop": ("FMI 3.0: native host in a C++ loop (_core.evaluate)",
                             lambda n, r: bench_native_loop(n, r, fmi3), args.loop_steps),
    }
    me_dir = tempfile.mkdtemp(prefix="lspi_bench_me_")
    me_fmu = _me_fmu(me_dir)
    paths.update({
        "me_native_py": ("native ME host (RK4, 1 sub-step), _core.Simulator.step per call (Python)",
                         lambda n, r: bench_me_native_py(me_fmu, n, r), args.steps),
        "me_native_loop": ("native ME host in a C++ loop (_core.evaluate)",
                           lambda n, r: bench_me_native_loop(me_fmu, n, r), args.loop_steps),
        "me_fmpy": ("FmuModelExchangePlant.step: fmpy FMU2Model + RK4 in Python",
                    lambda n, r: bench_me_fmpy(me_fmu, n, r), args.steps),
    })
    if _core.cvode_available():
        stiff_fmu = _test_fmu("pendulum_stiff_me", "me", me_dir)
        cvode = {"solver": "cvode"}
        paths.update({
            "me_cvode_native_py": ("native ME host (CVODE), _core.Simulator.step per call (Python)",
                                   lambda n, r: bench_me_native_py(me_fmu, n, r, **cvode), args.steps),
            "me_cvode_native_loop": ("native ME host (CVODE) in a C++ loop (_core.evaluate)",
                                     lambda n, r: bench_me_native_loop(me_fmu, n, r, **cvode), args.loop_steps // 10),
            "me_cvode_fmpy": ("FmuModelExchangePlant.step (CVODE): fmpy FMU2Model + fmpy.sundials",
                              lambda n, r: bench_me_fmpy(me_fmu, n, r, **cvode), args.steps // 10),
            "stiff_rk4_native_loop": (f"stiff pendulum, native ME host (RK4, {args.stiff_substeps} sub-steps), C++ loop",
                                      lambda n, r: bench_me_native_loop(stiff_fmu, n, r,
                                                                        substeps=args.stiff_substeps),
                                      args.loop_steps // 10),
            "stiff_cvode_native_loop": ("stiff pendulum, native ME host (CVODE), C++ loop",
                                        lambda n, r: bench_me_native_loop(stiff_fmu, n, r, **cvode),
                                        args.loop_steps // 10),
        })
    results: Dict[str, Dict[str, object]] = {}
    print(f"{'path':<24} {'us/step (median)':>17} {'min':>8} {'max':>8}  {'steps x repeats':>16}  description")
    for key, (label, fn, n) in paths.items():
        samples = fn(n, args.repeats)
        med = statistics.median(samples)
        results[key] = {"description": label, "us_per_step": med, "samples_us_per_step": samples,
                        "steps_per_repeat": n, "repeats": args.repeats}
        if key in TARGETS:
            results[key]["target_us_per_step"] = TARGETS[key]
            results[key]["meets_target"] = med <= TARGETS[key]
        print(f"{key:<24} {med:17.3f} {min(samples):8.3f} {max(samples):8.3f}  {f'{n} x {args.repeats}':>16}  {label}")

    speedup = results["FmuPlant"]["us_per_step"] / results["native_py"]["us_per_step"]  # type: ignore[operator]
    print(f"\nnative host per binding call vs FmuPlant.step: {speedup:.1f}x faster")
    for key, target in TARGETS.items():
        verdict = "met" if results[key]["meets_target"] else "MISSED"
        print(f"target {key:<16} <= {target:g} us/step: {verdict} ({results[key]['us_per_step']:.3f} us)")

    shutil.rmtree(me_dir, ignore_errors=True)
    write_report(args.out, {"benchmark": "fmu_step", "plant": PENDULUM, "fmi3_plant": fmi3.stem,
                            "unit": "microseconds per step (median of repeats)", "results": results})
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.exit(main())
