"""The greedy policy exported as dependency-free C (lspi.export.export_c): compiled with the
system C compiler as strict C99 and called through ctypes, it gives the library's greedy actions
for every kind of agent and action space, and bad arguments are named."""

from __future__ import annotations

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

import lspi
from lspi.export import export_c
from lspi.tasks import make_environment

CC = shutil.which("cc") or shutil.which("gcc")


def compiled(agent, tmp_path, name="policy"):
    header, source = export_c(agent, tmp_path, name)
    library = tmp_path / f"lib{name}.so"
    subprocess.run([CC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
                    source, "-o", str(library), "-lm"], check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(library))
    greedy = getattr(lib, f"{name}_greedy")
    greedy.restype = ctypes.c_double
    greedy.argtypes = [ctypes.POINTER(ctypes.c_double)]
    return lambda s: greedy(np.ascontiguousarray(s, dtype=np.float64).ctypes.data_as(ctypes.POINTER(ctypes.c_double)))


def pendulum_agents():
    box = ([-np.pi, -15 * np.pi], [np.pi, 15 * np.pi])
    yield lspi.Aolspi(state_box=box, width=0.1, action_range=(-3, 3), M=2, seed=1)
    yield lspi.Aolspi(state_box=box, width=0.1, action_range=(-3, 3), M=5, seed=1)
    yield lspi.Aolspi(state_box=box, width=0.1, actions=[-3.0, 0.0, 3.0], seed=1)
    yield lspi.Oklspi([0.2, 50.0, 0.1], actions=[-3.0, 0.0, 3.0], seed=1)
    yield lspi.Olspi(state_box=box, width=0.15, grid=(*box, [5, 5]), action_range=(-3, 3), M=3, seed=1)


@pytest.mark.parametrize("index", range(5))
def test_the_compiled_policy_gives_the_librarys_greedy_actions(index, tmp_path):
    agent = list(pendulum_agents())[index]
    env = make_environment("pendulum_swingup")
    agent.learn(env, 5, 100)
    greedy = compiled(agent, tmp_path)
    states = np.random.default_rng(index).uniform([-np.pi, -47], [np.pi, 47], size=(400, 2))
    mine = np.array([greedy(s) for s in states])
    theirs = np.array([agent.greedy(s) for s in states])
    if agent._agent.actions.is_discrete:
        assert (mine == theirs).mean() > 0.99  # only a near-tie (Q equal to rounding) may differ
    else:
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-9)


def test_an_untrained_agent_and_a_population_export(tmp_path):
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    assert compiled(agent, tmp_path, "empty")(np.zeros(2)) == agent.greedy(np.zeros(2)) == 0.0
    env = make_environment("pendulum_swingup")
    pop = lspi.WidthPopulation.from_env(env, widths=[0.1, 0.2], seed=2, population={"validation_episodes": 2})
    pop.learn(env, 3, 60)
    s = np.array([0.5, -3.0])
    assert compiled(pop, tmp_path, "pop")(s) == pytest.approx(pop.greedy(s), abs=1e-9)


def test_bad_arguments_are_named(tmp_path):
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    with pytest.raises(ValueError, match="name"):
        export_c(agent, tmp_path, "not an identifier")
    with pytest.raises(ValueError, match="directory"):
        export_c(agent, tmp_path / "missing")
    with pytest.raises(ValueError, match="agent"):
        export_c(object(), tmp_path)


def test_the_cli_exports_a_saved_agent(tmp_path, capsys):
    from lspi.studies.cli import main

    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    agent.save(tmp_path / "a.lspi")
    assert main(["export-c", str(tmp_path / "a.lspi"), str(tmp_path / "out"), "--name", "ctrl"]) == 0
    assert (tmp_path / "out" / "ctrl.c").is_file() and (tmp_path / "out" / "ctrl.h").is_file()
    assert main(["export-c", str(tmp_path / "missing.lspi"), str(tmp_path / "out")]) == 2
    assert "AGENT" in capsys.readouterr().err
