"""Issue 12, Integer and Boolean inputs and parameters in FMI 3.0, and the native host's checks of
them: tests/fmus/pendulum_fmi3_integer_input (an Int32 voltage level) and pendulum_fmi3_switch (a
Boolean switch with a Boolean parameter ``reversed``) are the FMI 2.0 test FMUs pendulum_integer_input
and pendulum_switch built with the FMI 3.0 wrapper. Through fmpy and the native host, they must give
the FMI 2.0 FMUs' trajectories bit for bit (the same table, equations and integration), refuse the
same values (not a whole number, outside the declared min and max, not 0 / 1) before any FMI call,
and take integer and Boolean parameters with the same checks."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

import lspi
from lspi.plants import FmuPlant, PlantValueError
from lspi.plants.native import native_simulator
from lspi.tasks import PlantSpec, make_environment

from fmu_builder import build_fmu

VOLTAGES = (-3.0, 3.0, 0.0, 2.0, -5.0, 1.0)  # -5: saturated to -3 by the model
SWITCH = PlantSpec("", "u_positive", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))
STATE = ["alpha", "alpha_dot"]
STARTS = ["alpha0", "alpha_dot0"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory: pytest.TempPathFactory) -> Dict[str, Path]:
    folder = tmp_path_factory.mktemp("fmi3_discrete")
    return {"integer2": build_fmu("pendulum_integer_input", folder),
            "switch2": build_fmu("pendulum_switch", folder),
            "integer3": build_fmu("pendulum_fmi3_integer_input", folder, wrapper="fmi3"),
            "switch3": build_fmu("pendulum_fmi3_switch", folder, wrapper="fmi3")}


def _steps(env, start, actions) -> np.ndarray:
    rows = [np.asarray(env.reset_to(np.asarray(start, dtype=float)))]
    for a in actions:
        state, *_ = env.step(a)
        rows.append(np.asarray(state))
    return np.array(rows)


def test_the_fmi3_integer_input_and_switch_pendulums_pass_fmpy_validate(fmus: Dict[str, Path]) -> None:
    from fmpy.validation import validate_fmu

    for name in ("integer3", "switch3", "switch2"):  # switch2: its new Boolean parameter
        assert validate_fmu(str(fmus[name])) == [], name


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_int32_actions_give_the_fmi2_integer_inputs_trajectories_bit_for_bit(fmus: Dict[str, Path],
                                                                            backend: str) -> None:
    fmi3 = make_environment("pendulum_swingup", backend=backend, fmu=fmus["integer3"])
    fmi2 = make_environment("pendulum_swingup", backend=backend, fmu=fmus["integer2"])
    actions = [VOLTAGES[(i // 20) % len(VOLTAGES)] for i in range(200)]
    for start in ([-math.pi, 0.0], [0.4, 3.0]):
        a, b = _steps(fmi3, start, actions), _steps(fmi2, start, actions)
        assert np.array_equal(a, b) and not np.array_equal(a[0], a[-1])


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_boolean_actions_give_the_fmi2_switchs_bang_bang_trajectories_bit_for_bit(fmus: Dict[str, Path],
                                                                                 backend: str) -> None:
    fmi3 = make_environment("pendulum_swingup", backend=backend, fmu=fmus["switch3"], spec=SWITCH)
    fmi2 = make_environment("pendulum_swingup", backend=backend, fmu=fmus["switch2"], spec=SWITCH)
    shipped = make_environment("pendulum_swingup", backend=backend)
    on = [1.0 if (i // 25) % 2 == 0 else 0.0 for i in range(200)]
    a = _steps(fmi3, [-math.pi, 0.0], on)
    assert np.array_equal(a, _steps(fmi2, [-math.pi, 0.0], on))
    assert np.array_equal(a, _steps(shipped, [-math.pi, 0.0], [3.0 if x else -3.0 for x in on]))


@pytest.mark.parametrize("fmu, backend", [("integer2", "native"), ("integer3", "native"), ("integer3", "fmpy")])
def test_an_integer_action_out_of_the_declared_range_is_refused_before_any_fmi_call(fmus: Dict[str, Path], fmu: str,
                                                                                   backend: str) -> None:
    # (fmpy with FMI 2.0: test_integer_inputs.py) The FMU would refuse 2000000 with an error that
    # ends the episode; refused before, the episode goes on.
    env = make_environment("pendulum_swingup", backend=backend, fmu=fmus[fmu])
    env.reset_to(np.array([0.3, -1.0]))
    type_name = "Integer" if fmu == "integer2" else "Int32"
    for bad in (2_000_000.0, -1_000_001.0, 0.5):
        with pytest.raises(ValueError) as caught:
            env.step(bad)
        text = str(caught.value)
        assert f"{type_name} input u" in text or f"input 'u' is an {type_name} input" in text, text
        assert "[-1000000, 1000000]" in text or (bad == 0.5 and "integral" in text), text
    state, *_ = env.step(1_000_000.0)  # the edge is a value
    assert np.isfinite(state).all()


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_an_agent_whose_actions_do_not_fit_an_int32_input_is_refused_up_front(fmus: Dict[str, Path],
                                                                              backend: str) -> None:
    env = make_environment("pendulum_swingup", backend=backend, fmu=fmus["integer3"])
    agent = lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.5, 3.0], seed=2)
    with pytest.raises(ValueError, match=r"input 'u' is an Int32 input with values in \[-1000000, 1000000\]"):
        agent.learn(env, 1, 5)
    assert agent.steps == 0
    lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.0, 3.0], seed=2).learn(env, 1, 5)


def _fmpy_trajectory(path: Path, inp: str, params: Dict[str, float], actions) -> np.ndarray:
    with FmuPlant(path, [inp], STATE, parameters=params) as plant:
        rows = [plant.reset({"alpha0": 0.2, "alpha_dot0": 1.0})]
        rows += [plant.step(a) for a in actions]
    return np.array(rows)


def _native_trajectory(path: Path, inp: str, params: Dict[str, float], actions) -> np.ndarray:
    sim = native_simulator(path, inp, STATE, STARTS)
    for name, value in params.items():
        sim.set_parameter(name, value)
    sim.set_state(np.array([0.2, 1.0]))
    rows = [sim.step(a) for a in actions]
    sim.close()
    return np.array(rows)


@pytest.mark.parametrize("version", ["2", "3"])
def test_integer_and_boolean_parameters_reach_the_fmu_alike_on_both_hosts(fmus: Dict[str, Path],
                                                                          version: str) -> None:
    levels, switch = fmus["integer" + version], fmus["switch" + version]
    volts = [VOLTAGES[(i // 10) % len(VOLTAGES)] for i in range(80)]
    on = [float((i // 20) % 2 == 0) for i in range(80)]
    four = _fmpy_trajectory(levels, "u", {"n_substeps": 4}, volts)
    assert np.array_equal(_native_trajectory(levels, "u", {"n_substeps": 4}, volts), four[1:])
    assert not np.array_equal(_fmpy_trajectory(levels, "u", {}, volts), four)  # it changed something
    reversed_ = _fmpy_trajectory(switch, "u_positive", {"reversed": True}, on)
    assert np.array_equal(_native_trajectory(switch, "u_positive", {"reversed": 1.0}, on), reversed_[1:])
    # reversed swaps the voltages: the switch's trajectory under `1 - on`
    assert np.array_equal(reversed_, _fmpy_trajectory(switch, "u_positive", {}, [1.0 - x for x in on]))


@pytest.mark.parametrize("version", ["2", "3"])
def test_bad_integer_and_boolean_parameter_values_are_refused_naming_the_parameter(fmus: Dict[str, Path],
                                                                                   version: str) -> None:
    int_type = "Integer" if version == "2" else "Int32"
    for name, path, bad, rule in (("n_substeps", fmus["integer" + version], 0, r"\[1, 1000000\]"),
                                  ("n_substeps", fmus["integer" + version], 2.5, "integral|whole number"),
                                  ("reversed", fmus["switch" + version], 0.5, r"0 \(false\) or 1 \(true\)")):
        inp = "u" if name == "n_substeps" else "u_positive"
        with FmuPlant(path, [inp], STATE) as plant:
            with pytest.raises(PlantValueError, match=rf"'{name}'.*{rule}|{rule}.*'{name}'"):
                plant.set_parameters({name: bad})
        sim = native_simulator(path, inp, STATE, STARTS)
        with pytest.raises(ValueError, match=rf"{rule}.*(parameter {name})|parameter {name}.*{rule}") as caught:
            sim.set_parameter(name, float(bad))
        if name == "n_substeps":
            assert f"{int_type} parameter n_substeps" in str(caught.value)
        sim.close()
