"""The native FMI host (:class:`lspi._core.FmuSimulator`, :mod:`lspi.plants.native`) against fmpy.

Both run the same binary with the same FMI calls, so trajectories and whole learning runs must
agree exactly, not merely closely.
"""

from __future__ import annotations

import gc
import math
import os

import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.plants import FmuPlant, PlantNotFoundError, path
from lspi.tasks import FmuPlantSimulator
from lspi.plants.native import FmuError, NativeFmuPlant, car_simulator, native_simulator, pendulum_simulator

PENDULUM = ("dc_motor_pendulum", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))
CAR = ("car_on_hill", "u", ("p", "p_dot"), ("p0", "p_dot0"))


@pytest.fixture(params=[PENDULUM, CAR], ids=["pendulum", "car"])
def both(request):
    name, u, outputs, starts = request.param
    native = native_simulator(path(name), u, outputs, starts)
    plant = FmuPlant(path(name), inputs=[u], outputs=list(outputs))
    yield native, plant, starts
    plant.close()
    native.close()


def test_same_trajectories_as_fmpy(both):
    native, plant, starts = both
    assert native.step_size == plant.step_size
    rng = np.random.default_rng(7)
    low, high = (np.array([-math.pi, -15 * math.pi]), np.array([math.pi, 15 * math.pi])) if starts[0] == "alpha0" \
        else (np.array([-1.0, -3.0]), np.array([1.0, 3.0]))
    umax = 3.0 if starts[0] == "alpha0" else 4.0
    for _ in range(4):
        s0 = rng.uniform(low, high)
        native.set_state(s0)
        plant.reset(dict(zip(starts, s0)))
        assert native.time == 0.0
        for k in range(200):
            u = float(rng.uniform(-1.2 * umax, 1.2 * umax))  # also beyond the saturation
            a, b = native.step(u), plant.step(u)
            assert np.array_equal(a, b), (k, a, b)
        assert native.time == plant.time


def test_convenience_simulators_have_the_shipped_names():
    with pendulum_simulator() as p, car_simulator() as c:
        assert (p.model_name, p.input, p.state_outputs, p.state_start_parameters, p.step_size) == \
            ("dc_motor_pendulum", "u", ["alpha", "alpha_dot"], ["alpha0", "alpha_dot0"], 0.005)
        assert (c.model_name, c.state_outputs, c.state_start_parameters, c.step_size) == \
            ("car_on_hill", ["p", "p_dot"], ["p0", "p_dot0"], 0.1)
        assert isinstance(p, _core.Simulator) and p.state_dim() == 2
        p.set_state([0.0, 0.0])
        assert np.array_equal(p.step(0.0), [0.0, 0.0])  # upright at rest is an equilibrium
        assert "dc_motor_pendulum" in repr(p)
    assert pendulum_simulator(step_size=0.01).step_size == 0.01


def _learn(simulator, trials=6, steps=150):
    agent = lspi.Aolspi([0.2, 50], action_range=(-3, 3), M=2, mu0=0.5, seed=1)
    env = _core.TaskEnvironment(_core.PendulumSwingup(), simulator)
    records = _core.learn(agent._agent, env, trials, steps, _core.ExplorationSchedule(0.95, 0.05, steps))
    return agent, records


def test_learning_through_native_and_fmpy_agrees_exactly():
    name, u, outputs, starts = PENDULUM
    native = native_simulator(path(name), u, outputs, starts)
    with FmuPlant(path(name), inputs=[u], outputs=list(outputs)) as plant:
        agent_n, rec_n = _learn(native)
        agent_f, rec_f = _learn(FmuPlantSimulator(plant, starts))
    assert agent_n.dictionary_size > 5
    assert agent_n.dictionary_size == agent_f.dictionary_size
    assert np.array_equal(agent_n.dictionary, agent_f.dictionary)
    assert np.array_equal(agent_n.theta, agent_f.theta)
    assert [(r.steps, r.total_reward, r.dictionary_size) for r in rec_n] == \
        [(r.steps, r.total_reward, r.dictionary_size) for r in rec_f]
    assert native.time == pytest.approx(150 * 0.005)


def test_task_environment_keeps_the_native_simulator_alive():
    env = _core.TaskEnvironment(_core.PendulumSwingup(), pendulum_simulator())
    gc.collect()
    s = env.reset_to(np.array([0.1, 0.0]))
    s2, reward, terminal, truncated = env.step(0.0)
    assert s2[0] > s[0] and reward < 0 and not terminal and not truncated


def test_bad_names_are_value_errors():
    name, u, outputs, starts = PENDULUM
    fmu = path(name)
    with pytest.raises(ValueError, match=r"dc_motor_pendulum', got 'v': there is no variable"):
        native_simulator(fmu, "v", outputs, starts)
    with pytest.raises(ValueError, match="'alpha' has causality output"):
        native_simulator(fmu, "alpha", outputs, starts)
    with pytest.raises(ValueError, match="'n_substeps' is of type Integer"):
        native_simulator(fmu, u, outputs, ("alpha0", "n_substeps"))
    with pytest.raises(ValueError, match="step_size"):
        native_simulator(fmu, u, outputs, starts, step_size=-0.005)
    with pendulum_simulator() as sim:
        with pytest.raises(ValueError, match="alpha_dot"):
            sim.set_parameter("alpha_dot", 1.0)
        with pytest.raises(ValueError, match="state"):
            sim.set_state([0.0, 0.0, 0.0])
        sim.set_state([0.0, 0.0])
        with pytest.raises(ValueError, match="action"):
            sim.step(float("nan"))


def test_fmu_errors_name_the_call_and_time(tmp_path):
    assert issubclass(FmuError, RuntimeError) and FmuError is _core.FmuError
    with pendulum_simulator() as sim:
        with pytest.raises(FmuError, match="call set_state first"):
            sim.step(0.0)
        with pytest.raises(FmuError, match=r"fmi2SetReal returned fmi2Error at t = 0 s \(setting R = 0\)"
                                           r".*The FMU logged: .*outside its range"):
            sim.set_parameter("R", 0.0)
        sim.set_state([0.2, 0.0])
        sim.step(0.0)
        sim.set_parameter("J", 1e-320)  # the next step's state is not finite
        with pytest.raises(FmuError, match=r"fmi2DoStep returned fmi2Error at t = 0.005 s"):
            sim.step(0.0)
        assert not sim.initialized
        sim.set_parameter("J", 1.91e-4)
        sim.set_state([0.2, 0.0])
        sim.step(0.0)
    with pytest.raises(FileNotFoundError):
        native_simulator(tmp_path / "missing.fmu", *PENDULUM[1:])
    with pytest.raises(PlantNotFoundError):
        native_simulator(tmp_path / "missing.fmu", *PENDULUM[1:])
    not_zip = tmp_path / "not_a.fmu"
    not_zip.write_text("hello")
    with pytest.raises(FmuError, match="could not extract"):
        native_simulator(not_zip, *PENDULUM[1:])
    with pytest.raises(FmuError, match="no such directory"):
        _core.FmuSimulator(tmp_path / "nowhere", *PENDULUM[1:])


def test_parameters_are_kept_for_every_episode():
    with pendulum_simulator() as base, pendulum_simulator(parameters={"J": 2 * 1.91e-4}) as heavy:
        for sim in (base, heavy):
            sim.set_state([0.5, 0.0])
        b, h = base.step(0.0), heavy.step(0.0)
        heavy.set_state([0.5, 0.0])
        assert np.array_equal(heavy.step(0.0), h)
        assert h[1] == pytest.approx(0.5 * b[1], rel=5e-3)


def test_extracted_files_are_removed_at_close_and_collection():
    sim = pendulum_simulator()
    folder = sim.extracted_dir
    assert os.path.isfile(os.path.join(folder, "modelDescription.xml"))
    sim.close()
    assert sim.closed and not os.path.exists(folder)
    sim.close()  # idempotent
    sim = pendulum_simulator()
    folder = sim.extracted_dir
    del sim
    gc.collect()
    assert not os.path.exists(folder)


def test_native_subclass_is_a_simulator():
    assert issubclass(NativeFmuPlant, _core.FmuSimulator)
    assert issubclass(_core.FmuSimulator, _core.Simulator)
