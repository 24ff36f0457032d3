"""Issue 12, a task for the user's own plant in a few lines (lspi.tasks.declare_task,
lspi::DeclaredTask): the paper's two tasks declared as data learn and score bit for bit as their
C++ classes; a user's FMU with its own names and a declared task runs in the C++ loop; bad
declarations are named."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.tasks import PLANTS, PlantSpec, declare_task, fmu_environment, make_environment, score

from fmu_builder import build_fmu

PI = math.pi


def declared_pendulum():
    return declare_task(([-PI, -15 * PI], [PI, 15 * PI]), _core.PendulumSwingup().score_states, 50,
                        name="my pendulum", state_weights=[5.0, 0.1], action_weight=1.0)


def declared_car():
    return declare_task(([-1.0, -3.0], [1.0, 3.0]), _core.CarOnHill().score_states, 100, name="my car",
                        allowed_box=([-1.0, -3.0], [math.inf, 3.0]), exit_reward=-1.0,
                        goal_box=([1.0, -math.inf], [math.inf, math.inf]), goal_reward=1.0,
                        score_discount=0.97, score_discounts_first_reward=True)


def test_the_pendulum_declared_scores_as_the_papers_task():
    """The same formula; a compiler may fuse its multiply-adds differently in the two (the reward
    agrees to rounding), so a learnt policy is scored on both: the trajectories are the same, the
    score to 1e-12."""
    paper = make_environment("pendulum_swingup")
    mine = fmu_environment(lspi.plants.path("dc_motor_pendulum"), PLANTS["dc_motor_pendulum"], declared_pendulum())
    task, rng = declared_pendulum(), np.random.default_rng(0)
    for _ in range(1000):
        s, s2, u = rng.uniform(-50, 50, 2), rng.uniform(-50, 50, 2), rng.uniform(-3, 3)
        expected, _ = paper.task.outcome(s, u, s2)
        assert task.outcome(s, u, s2)[0] == pytest.approx(expected, rel=1e-15, abs=1e-300)
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=2, solver="sherman-morrison")
    agent.learn(paper, 8, 150)
    assert score(agent, mine) == pytest.approx(score(agent, paper), rel=1e-12)


def test_the_car_declared_learns_and_scores_as_the_papers_task():
    paper = make_environment("car_on_hill")
    mine = fmu_environment(lspi.plants.path("car_on_hill"), PLANTS["car_on_hill"], declared_car())
    agents = []
    for env in (paper, mine):
        agent = lspi.Oklspi([0.1, 0.5, 2.0], actions=[-4.0, 4.0], gamma=0.97, seed=3)
        agent.learn(env, 20, 20)
        agents.append(agent)
    assert np.array_equal(agents[0].theta, agents[1].theta)
    assert score(agents[0], paper) == score(agents[1], mine)


def test_a_users_own_plant_and_task_in_a_few_lines(tmp_path):
    """A tool-style FMU (its states are outputs with start values) and a balancing task around the
    upright position that ends when the pole falls past 1 rad."""
    fmu = build_fmu("pendulum_start_values", tmp_path)
    task = declare_task(([-0.3, -1.0], [0.3, 1.0]), [[0.2, 0.0], [-0.2, 0.5]], 100, name="balance",
                        state_weights=[1.0, 0.01], action_weight=0.01,
                        allowed_box=([-1.0, -math.inf], [1.0, math.inf]), exit_reward=-100.0)
    env = fmu_environment(fmu, PlantSpec("", "u", ("alpha", "alpha_dot")), task)
    agent = lspi.Aolspi([0.05, 0.5], action_range=(-3.0, 3.0), seed=1, solver="sherman-morrison")
    records = agent.learn(env, 10, 100).history
    assert len(records) == 10 and any(r["terminated"] for r in records)  # some trials fell and ended
    env.reset_to(np.array([0.99, 30.0]))
    _, reward, terminal, _ = env.step(3.0)
    assert terminal and reward == -100.0
    assert math.isfinite(score(agent, env))


@pytest.mark.parametrize("kwargs,message", [
    ({"initial_box": ([0.0, 0.0], [-1.0, 1.0])}, "initial box"),
    ({"initial_box": ([0.0], [1.0, 1.0])}, "initial box"),
    ({"initial_box": 3.0}, "initial_box"),
    ({"state_weights": [-1.0, 0.0]}, "state_weights"),
    ({"setpoint": [0.0, 0.0, 0.0]}, "setpoint"),
    ({"score_states": np.zeros((2, 3))}, "score_states"),
    ({"score_steps": 0}, "score_steps"),
    ({"score_discount": 2.0}, "score_discount"),
    ({"goal_box": ([0.0, 0.0], [1.0])}, "goal box"),
    ({"action_weight": math.nan}, "action_weight"),
])
def test_bad_declarations_are_named(kwargs, message):
    arguments = {"initial_box": ([-1.0, -1.0], [1.0, 1.0]), "score_states": np.zeros((1, 2)), "score_steps": 10,
                 **kwargs}
    with pytest.raises((ValueError, TypeError), match=message):
        declare_task(**arguments)


def test_a_task_and_a_plant_that_do_not_fit_are_refused():
    with pytest.raises(ValueError, match="spec.outputs"):
        fmu_environment(lspi.plants.path("dc_motor_pendulum"), PlantSpec("", "u", ("alpha",), ("alpha0",)),
                        declared_pendulum())
    with pytest.raises(TypeError, match="task"):
        fmu_environment(lspi.plants.path("dc_motor_pendulum"), PLANTS["dc_motor_pendulum"], "swing up")


@pytest.mark.parametrize("kwargs,error,message", [
    ({"reward_on_next_state": "no"}, TypeError, "reward_on_next_state"),
    ({"score_discounts_first_reward": "False"}, TypeError, "score_discounts_first_reward"),
    ({"action_weight": "1"}, TypeError, "action_weight"),
    ({"initial_box": ([[-1.0, -1.0]], [[1.0, 1.0]])}, ValueError, "initial_box"),
    ({"name": None}, TypeError, "name"),
    ({"score_states": None}, ValueError, "score_states"),
])
def test_declare_task_takes_its_arguments_as_given(kwargs, error, message):
    arguments = {"initial_box": ([-1.0, -1.0], [1.0, 1.0]), "score_states": np.zeros((1, 2)), "score_steps": 10,
                 **kwargs}
    with pytest.raises(error, match=message):
        declare_task(**arguments)
    box = np.array([[-1.0, -1.0], [1.0, 1.0]])  # a (2, n) array as the box is fine
    assert declare_task(box, np.zeros((1, 2)), 10).state_dim == 2


def test_fmu_environment_names_a_spec_of_the_wrong_type():
    with pytest.raises(TypeError, match="spec"):
        fmu_environment(lspi.plants.path("dc_motor_pendulum"), ("u", ("alpha", "alpha_dot")), declared_pendulum())
