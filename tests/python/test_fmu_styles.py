"""Issue 12, any FMU drops in: a user's FMU in the export style of most modelling tools (the states
are outputs with initial="exact" start values, no start parameters; tests/fmus/pendulum_start_values,
the shipped pendulum's equations under other conventions) is reset to any state through those start
values, through fmpy (lspi.plants.FmuPlant) and the native host, and gives the shipped pendulum's
trajectories and learning bit for bit. Its names map onto the paper's task in one line (PlantSpec)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lspi
from lspi.plants import FmuPlant, PlantError
from lspi.tasks import PlantSpec, make_environment

from fmu_builder import build_fmu

STYLE = PlantSpec("", "u", ("alpha", "alpha_dot"))  # () start variables: the outputs' own start values


@pytest.fixture(scope="module")
def styled_fmu(tmp_path_factory):
    return build_fmu("pendulum_start_values", tmp_path_factory.mktemp("fmus"))


def trajectory(env, start, steps=150):
    state = env.reset_to(np.asarray(start, dtype=float))
    states = [np.asarray(state)]
    for i in range(steps):
        state, *_ = env.step(3.0 * math.sin(0.05 * i))
        states.append(np.asarray(state))
    return np.array(states)


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_a_start_value_style_fmu_gives_the_shipped_pendulums_trajectories(styled_fmu, backend):
    shipped = make_environment("pendulum_swingup", backend=backend)
    styled = make_environment("pendulum_swingup", backend=backend, fmu=styled_fmu, spec=STYLE)
    for start in ([-math.pi + 0.2, 1.0], [0.3, -20.0], [-math.pi, 0.0]):
        assert np.array_equal(trajectory(styled, start), trajectory(shipped, start))


def test_an_agent_learns_the_same_through_either_style(styled_fmu):
    results = []
    for env in (make_environment("pendulum_swingup"),
                make_environment("pendulum_swingup", fmu=styled_fmu, spec=STYLE)):
        agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=4, solver="sherman-morrison")
        agent.learn(env, 10, 150)
        results.append((np.asarray(agent.dictionary), agent.theta))
    assert np.array_equal(results[0][0], results[1][0]) and np.array_equal(results[0][1], results[1][1])


def test_the_test_fmu_passes_fmpy_validate(styled_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(styled_fmu)) == []


def test_fmu_plant_sets_start_values_of_exact_outputs_only_before_initialization(styled_fmu):
    with FmuPlant(styled_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        assert np.array_equal(plant.reset({"alpha": 0.5, "alpha_dot": -2.0}), [0.5, -2.0])
        with pytest.raises(PlantError, match="alpha"):
            plant.set_parameters({"alpha": 0.1})  # an output: not a parameter, and initialized now
    shipped = lspi.plants.path("dc_motor_pendulum")
    with FmuPlant(shipped, inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        with pytest.raises(PlantError, match="initial='calculated'"):
            plant.reset({"alpha": 0.5})  # a calculated output cannot be set, even before initialization


def test_names_that_do_not_fit_are_refused(styled_fmu):
    with pytest.raises(ValueError, match="state_start_parameters"):
        make_environment("pendulum_swingup", fmu=lspi.plants.path("dc_motor_pendulum"), spec=STYLE)
    with pytest.raises(ValueError, match="spec.outputs"):
        make_environment("pendulum_swingup", fmu=styled_fmu, spec=PlantSpec("", "u", ("alpha",)))
    with pytest.raises(ValueError, match="spec"):
        make_environment("pendulum_swingup", spec=STYLE)  # names without the FMU they describe
    with pytest.raises(TypeError, match="spec"):
        make_environment("pendulum_swingup", fmu=styled_fmu, spec=("u", ("alpha", "alpha_dot")))


@pytest.mark.parametrize("starts,message", [
    (("alpha", "alpha"), "distinct"), (("u", "alpha_dot"), "cannot set the initial state"),
    (("nope", "alpha_dot"), "no variable"), (("alpha", "n_substeps"), "cannot set the initial state"),
])
def test_the_fmpy_host_checks_start_variables_as_the_native_host_does(styled_fmu, starts, message):
    """The review: fmpy built a wrong initial state where the native host refused."""
    for backend in ("fmpy", "native"):
        with pytest.raises(ValueError, match=message if backend == "fmpy" else "state_start_parameters"):
            make_environment("pendulum_swingup", backend=backend, fmu=styled_fmu,
                             spec=PlantSpec("", "u", ("alpha", "alpha_dot"), starts))


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_a_plant_without_input_runs_on_its_own(tmp_path, backend):
    """An autonomous plant (tests/fmus/pendulum_free, no input), PlantSpec input "": the action is
    ignored, and the trajectory is the shipped pendulum's under u = 0, bit for bit."""
    free = build_fmu("pendulum_free", tmp_path)
    task = lspi.tasks.declare_task(([-math.pi, -15 * math.pi], [math.pi, 15 * math.pi]), np.zeros((1, 2)), 50,
                                   state_weights=[5.0, 0.1])
    env = lspi.tasks.fmu_environment(free, PlantSpec("", "", ("alpha", "alpha_dot")), task, backend=backend)
    shipped = make_environment("pendulum_swingup", backend=backend)
    state, reference = env.reset_to(np.array([-math.pi + 0.3, 2.0])), shipped.reset_to(np.array([-math.pi + 0.3, 2.0]))
    for i in range(200):
        state, *_ = env.step(3.0 * i)  # no input carries it
        reference, *_ = shipped.step(0.0)
        assert np.array_equal(state, reference), i
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(free)) == []
