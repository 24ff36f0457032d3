"""Relative kernel widths (lspi.widths): the mapping is exact, the boxes come from the task, a
gymnasium Box or an FMU, unbounded variables follow the documented rule, bad input is named."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lspi
from lspi.tasks import make_environment
from lspi.widths import fmu_state_box, relative_sigma, relative_widths, state_box

PENDULUM_BOX = ([-math.pi, -15 * math.pi], [math.pi, 15 * math.pi])


def test_relative_sigma_is_width_times_range_squared():
    sigma = relative_sigma(([0.0, -2.0, 10.0], [1.0, 2.0, 30.0]), 0.1)
    np.testing.assert_array_equal(sigma, [(0.1 * 1.0) ** 2, (0.1 * 4.0) ** 2, (0.1 * 20.0) ** 2])
    np.testing.assert_array_equal(relative_sigma(([0, 0], [2, 4]), [0.5, 0.25]), [1.0, 1.0])
    np.testing.assert_allclose(relative_widths(sigma, ([0.0, -2.0, 10.0], [1.0, 2.0, 30.0])), [0.1] * 3, rtol=1e-15)


def test_table_5_is_about_one_relative_width():
    """The paper's pendulum variances (0.2, 50) are widths 0.071 and 0.075 of S_p."""
    np.testing.assert_allclose(relative_widths([0.2, 50.0], PENDULUM_BOX), [0.0712, 0.0750], atol=5e-4)


def test_task_environments_give_their_state_space():
    low, high = state_box(make_environment("pendulum_swingup"))
    np.testing.assert_array_equal(low, PENDULUM_BOX[0])
    np.testing.assert_array_equal(high, PENDULUM_BOX[1])
    low, high = state_box(make_environment("car_on_hill"))
    np.testing.assert_array_equal(low, [-1.0, -3.0])
    np.testing.assert_array_equal(high, [1.0, 3.0])


def test_agents_take_a_box_and_a_width_instead_of_sigma():
    env = make_environment("pendulum_swingup")
    agent = lspi.Aolspi(state_box=env, width=0.07, action_range=(-3, 3))
    np.testing.assert_allclose(agent.config["sigma"], relative_sigma(PENDULUM_BOX, 0.07), rtol=1e-15)
    okl = lspi.Oklspi(state_box=([-1, -3], [1, 3]), width=0.1, actions=[-4, 4])
    np.testing.assert_allclose(okl.config["sigma"], [0.2 ** 2, 0.6 ** 2, 0.8 ** 2], rtol=1e-15)
    olspi = lspi.Olspi(state_box=PENDULUM_BOX, width=0.1, grid=(*PENDULUM_BOX, [3, 3]), action_range=(-3, 3))
    np.testing.assert_allclose(olspi.config["sigma"], relative_sigma(PENDULUM_BOX, 0.1))
    with pytest.raises(ValueError, match="not both"):
        lspi.Aolspi([0.2, 50.0], state_box=env, width=0.1, action_range=(-3, 3))
    with pytest.raises(ValueError, match="sigma"):
        lspi.Aolspi(action_range=(-3, 3))
    with pytest.raises(ValueError, match="two action values"):
        lspi.Oklspi(state_box=([-1, -3], [1, 3]), width=0.1, actions=[4])


@pytest.mark.parametrize("box,width,argument", [
    (([0.0], [0.0]), 0.1, "high > low"),
    (([1.0, 0.0], [0.0, 1.0]), 0.1, "high > low"),
    (([np.nan], [1.0]), 0.1, "NaN"),
    (([0.0], [np.inf]), 0.1, "finite"),
    (([0.0, 0.0], [1.0, 1.0]), [0.1, 0.1, 0.1], "width"),
    (([0.0], [1.0]), -0.1, "width"),
    (([0.0], [1.0]), 0.0, "width"),
    (([0.0], [1e-200]), 1e-200, "width"),
    (([], []), 0.1, "state_box"),
])
def test_bad_boxes_and_widths_are_named(box, width, argument):
    with pytest.raises(ValueError, match=argument):
        relative_sigma(box, width)


def test_unbounded_observations_follow_the_documented_rule():
    """CartPole's velocities are unbounded: their range is the 1st-99th percentile of random steps,
    widened by 10 % a side; the same seed gives the same box, the bounded ones stay as declared."""
    gym = pytest.importorskip("gymnasium")
    first = state_box(gym.make("CartPole-v1"), samples=500, seed=3)
    again = state_box(gym.make("CartPole-v1"), samples=500, seed=3)
    np.testing.assert_array_equal(first[0], again[0])
    env = gym.make("CartPole-v1")
    np.testing.assert_array_equal(first[0][[0, 2]], env.observation_space.low[[0, 2]])
    # Independently: the rule applied to the same random steps.
    env.action_space.seed(3)
    obs, _ = env.reset(seed=3)
    seen = [obs]
    for _ in range(500):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        seen.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            seen.append(obs)
    data = np.vstack(seen).astype(np.float64)
    lo, hi = np.percentile(data, 1, axis=0), np.percentile(data, 99, axis=0)
    np.testing.assert_allclose(first[0][[1, 3]], (lo - 0.1 * (hi - lo))[[1, 3]], rtol=1e-12)
    np.testing.assert_allclose(first[1][[1, 3]], (hi + 0.1 * (hi - lo))[[1, 3]], rtol=1e-12)
    assert np.isfinite(first[0]).all() and np.isfinite(first[1]).all()


def test_fmu_state_box_reads_min_and_max():
    """The shipped pendulum declares no bounds on its outputs: infinite, as the FMU says."""
    from lspi.plants import path as fmu_path

    low, high = fmu_state_box(fmu_path("dc_motor_pendulum"), ["alpha", "alpha_dot"])
    assert np.isinf(low).all() and np.isinf(high).all()
    with pytest.raises(ValueError, match="not a variable"):
        fmu_state_box(fmu_path("dc_motor_pendulum"), ["nope"])


def test_from_env_takes_the_problem_from_the_environment():
    from lspi.tasks import make_environment

    pendulum = lspi.Aolspi.from_env(make_environment("pendulum_swingup"), seed=1)
    assert pendulum.config["gamma"] == 0.99 and pendulum.config["action_range"] == [-3.0, 3.0]
    np.testing.assert_allclose(pendulum.config["sigma"], relative_sigma(PENDULUM_BOX, 0.075), rtol=1e-15)
    car = lspi.Oklspi.from_env(make_environment("car_on_hill"), width=0.1)
    assert car.config["gamma"] == 0.97 and car.config["actions"] == [-4.0, 4.0]
    np.testing.assert_allclose(car.config["sigma"], [0.2 ** 2, 0.6 ** 2, 0.8 ** 2], rtol=1e-15)
    assert lspi.Aolspi.from_env(make_environment("pendulum_swingup"), gamma=0.9).config["gamma"] == 0.9
    # an env with an action interval gives continuous-action OKLSPI (issue 14), the action's
    # variance from the same relative width over the interval
    continuous = lspi.Oklspi.from_env(make_environment("pendulum_swingup"))
    assert continuous.config["action_range"] == [-3.0, 3.0] and "actions" not in continuous.config
    np.testing.assert_allclose(continuous.config["sigma"][-1], (0.075 * 6.0) ** 2, rtol=1e-15)
    with pytest.raises(TypeError, match="grid"):
        lspi.Olspi.from_env(make_environment("pendulum_swingup"))


def test_from_env_on_gymnasium_spaces():
    gym = pytest.importorskip("gymnasium")
    pendulum = lspi.Aolspi.from_env(gym.make("Pendulum-v1"), seed=2)
    assert pendulum.config["action_range"] == [-2.0, 2.0] and pendulum.config["gamma"] == 0.99
    cartpole = lspi.Aolspi.from_env(gym.make("CartPole-v1"), seed=3)
    assert cartpole.config["actions"] == [0.0, 1.0] and len(cartpole.config["sigma"]) == 4
    env = gym.make("CartPole-v1")
    cartpole.learn(env, 2, 50)  # the agent fits its env: GymEnvironment.check_actions accepts it
    assert cartpole.steps > 0
