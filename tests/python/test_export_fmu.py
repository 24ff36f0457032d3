"""The greedy policy as a controller FMU (lspi.export.export_fmu): it passes `fmpy validate`, and a
closed loop of the controller FMU and the plant FMU co-simulated by fmpy alone (no lspi in the
loop) gives the library's score (37)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import lspi
from lspi import plants
from lspi.export import export_fmu
from lspi.tasks import make_environment, score


def slave(path, tmp_path, name):
    folder = extract(str(path), str(tmp_path / name))
    description = read_model_description(folder)
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=folder,
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    return fmu, refs


def closed_loop_score(controller_fmu, tmp_path, task, steps, h=0.005):
    """Score (37) of the loop controller FMU -> plant FMU, stepped by fmpy (Gauss-Seidel)."""
    plant, p = slave(plants.path("dc_motor_pendulum"), tmp_path, "plant")
    ctrl, c = slave(controller_fmu, tmp_path, "ctrl")
    plant.instantiate()
    ctrl.instantiate()
    total = 0.0
    states = np.asarray(task.score_states)
    for k, s0 in enumerate(states):
        if k:
            plant.reset()
            ctrl.reset()
        plant.setReal([p["alpha0"], p["alpha_dot0"]], [float(s0[0]), float(s0[1])])
        for fmu in (plant, ctrl):
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
        t = 0.0
        state = np.array(plant.getReal([p["alpha"], p["alpha_dot"]]))
        for _ in range(steps):
            ctrl.setReal([c["alpha"], c["alpha_dot"]], list(state))
            ctrl.doStep(t, h)
            (u,) = ctrl.getReal([c["u"]])
            plant.setReal([p["u"]], [u])
            plant.doStep(t, h)
            t += h
            nxt = np.array(plant.getReal([p["alpha"], p["alpha_dot"]]))
            total += task.outcome(state, u, nxt)[0]
            state = nxt
    for fmu in (plant, ctrl):
        fmu.terminate()
        fmu.freeInstance()
    return total / len(states)


def test_the_controller_fmu_validates_and_closes_the_loop_with_the_librarys_score(tmp_path):
    env = make_environment("pendulum_swingup")
    agent = lspi.Aolspi.from_env(env, width=0.1, seed=1, solver="sherman-morrison")
    agent.learn(env, 30, 150)
    fmu = export_fmu(agent, tmp_path / "controller.fmu", input_names=["alpha", "alpha_dot"], step_size=0.005)
    assert validate_fmu(fmu) == []
    expected = score(agent, env)
    measured = closed_loop_score(fmu, tmp_path, env.task, int(env.task.score_steps))
    assert measured == pytest.approx(expected, rel=1e-9)
    # The value output is the library's Q of the greedy action (to rounding of the sum), on 10^4 states.
    ctrl, c = slave(fmu, tmp_path, "values")
    ctrl.instantiate()
    ctrl.setupExperiment(startTime=0.0)
    ctrl.enterInitializationMode()
    ctrl.exitInitializationMode()
    t = 0.0
    for s in np.random.default_rng(0).uniform([-np.pi, -47], [np.pi, 47], size=(10_000, 2)):
        ctrl.setReal([c["alpha"], c["alpha_dot"]], list(s))
        ctrl.doStep(t, 0.005)
        t += 0.005
        u, q = ctrl.getReal([c["u"], c["q"]])
        assert u == pytest.approx(agent.greedy(s), abs=1e-9)
        assert q == pytest.approx(agent.q(s, agent.greedy(s)), rel=1e-12, abs=1e-9)
    ctrl.terminate()
    ctrl.freeInstance()


def test_bad_arguments_are_named(tmp_path):
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    with pytest.raises(ValueError, match="name"):
        export_fmu(agent, tmp_path / "c.fmu", name="a b")
    with pytest.raises(ValueError, match="input_names"):
        export_fmu(agent, tmp_path / "c.fmu", input_names=["a"])
    with pytest.raises(ValueError, match="input_names"):
        export_fmu(agent, tmp_path / "c.fmu", input_names=["u", "b"])
    with pytest.raises(ValueError, match="input_names"):
        export_fmu(agent, tmp_path / "c.fmu", input_names=["q", "b"])
    with pytest.raises(ValueError, match="step_size"):
        export_fmu(agent, tmp_path / "c.fmu", step_size=-1.0)
    with pytest.raises(ValueError, match="directory"):
        export_fmu(agent, tmp_path)
    with pytest.raises(ValueError, match="agent"):
        export_fmu(object(), tmp_path / "c.fmu")
    assert shutil.which("cc") or shutil.which("gcc")


def test_the_cli_exports_a_saved_agent(tmp_path):
    from lspi.studies.cli import main

    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    agent.save(tmp_path / "a.lspi")
    assert main(["export-fmu", str(tmp_path / "a.lspi"), str(tmp_path / "c.fmu"), "--inputs", "alpha,alpha_dot",
                 "--step-size", "0.005"]) == 0
    assert validate_fmu(str(tmp_path / "c.fmu")) == []
    assert main(["export-fmu", str(tmp_path / "a.lspi"), str(tmp_path / "d.fmu"), "--inputs", "one"]) == 2


def test_every_agent_kind_exports_and_names_are_escaped(tmp_path):
    """The review: OLSPI's export failed, and '??/' in a name was a trigraph to the C compiler."""
    box = ([-np.pi, -47.0], [np.pi, 47.0])
    agents = [lspi.Olspi(state_box=box, width=0.2, grid=(*box, [3, 3]), action_range=(-3, 3)),
              lspi.Oklspi([0.2, 50.0, 0.1], actions=[-3.0, 3.0]),
              lspi.Aolspi(state_box=box, width=0.1, actions=[-3.0, 0.0, 3.0])]
    for k, agent in enumerate(agents):
        path = export_fmu(agent, tmp_path / f"c{k}.fmu", input_names=['a??/"b', "c??=d"])
        assert validate_fmu(path) == [], type(agent).__name__
        description = read_model_description(path)
        assert [v.name for v in description.modelVariables][:2] == ['a??/"b', "c??=d"]


def test_an_fmu_replacing_another_keeps_its_permissions(tmp_path):
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    target = tmp_path / "c.fmu"
    target.write_bytes(b"old")
    target.chmod(0o664)
    export_fmu(agent, target)
    assert (target.stat().st_mode & 0o777) == 0o664 and validate_fmu(str(target)) == []
