"""Tasks on FMU plants, and the gymnasium environments built on them."""

from __future__ import annotations

import numpy as np
import pytest

import lspi
from lspi import tasks
from standins import PENDULUM_S0, pendulum_step

BACKENDS = ["native", "fmpy"]


@pytest.fixture
def gym():
    """gymnasium, with lspi's environments registered; skips only the tests that take it."""
    gym = pytest.importorskip("gymnasium", reason="needs gymnasium (pip install 'lspi[gym]')")
    import lspi.envs  # noqa: F401  (registers the environments)

    return gym


def test_pendulum_task_definition():
    task = tasks.make_task("pendulum_swingup")
    s, s2 = np.array([0.5, -2.0]), np.array([0.6, -1.0])
    reward, terminal = task.outcome(s, 1.5, s2)
    assert reward == pytest.approx(-5 * 0.25 - 0.1 * 4.0 - 1.5**2)  # at the current state
    assert not terminal
    np.testing.assert_allclose(task.score_states, PENDULUM_S0)
    assert (task.score_steps, task.score_discount) == (50, 1.0)
    x0 = task.sample_initial_state(3)
    assert -np.pi <= x0[0] < np.pi and abs(x0[1]) <= 15 * np.pi


@pytest.mark.parametrize("p,v,reward,terminal", [
    (-1.01, 0.0, -1.0, True), (0.2, 3.2, -1.0, True), (1.0, 2.9, 1.0, True), (1.2, -3.5, -1.0, True),
    (0.3, 1.0, 0.0, False),
])
def test_car_task_definition(p, v, reward, terminal):
    task = tasks.make_task("car_on_hill")
    assert task.outcome(np.zeros(2), 4.0, np.array([p, v])) == (reward, terminal)
    assert task.score_discount == 0.97 and task.score_discounts_first_reward
    np.testing.assert_array_equal(task.score_states, [[-0.8, 0.0], [-0.4, 0.0], [0.0, 0.0]])


@pytest.mark.parametrize("backend", BACKENDS)
def test_task_environment_steps_the_fmu_like_the_equations(backend):
    env = tasks.make_environment("pendulum_swingup", backend=backend)
    x = env.reset_to(np.array([0.3, -1.0]))
    expected = np.array([0.3, -1.0])
    for k in range(200):
        u = 3.0 * np.sin(0.05 * k)
        x, reward, terminal, truncated = env.step(u)
        expected_reward = -5 * expected[0] ** 2 - 0.1 * expected[1] ** 2 - u * u
        expected = pendulum_step(expected, u)
        assert reward == pytest.approx(expected_reward, rel=1e-9, abs=1e-9)
        assert not terminal and not truncated
    np.testing.assert_allclose(x, expected, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_car_terminates(backend):
    env = tasks.make_environment("car_on_hill", backend=backend)
    env.reset_to(np.array([0.9, 2.0]))
    for _ in range(10):
        _, reward, terminal, _ = env.step(4.0)
        if terminal:
            break
    assert terminal and reward == 1.0


def test_native_and_fmpy_learn_the_same():
    """The same agent seed gives the same dictionary and theta through both simulators."""
    results = []
    for backend in BACKENDS:
        env = tasks.make_environment("pendulum_swingup", backend=backend)
        agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), M=2, mu0=0.5, seed=4)
        agent.learn(env, 4, 150)
        results.append((agent.dictionary, agent.theta, tasks.score(agent, env)))
    np.testing.assert_array_equal(results[0][0], results[1][0])
    np.testing.assert_array_equal(results[0][1], results[1][1])
    assert results[0][2] == results[1][2]


# The action space is the motor voltage in volts, [-3, 3], on purpose (physical units); gymnasium
# only recommends, with a warning, a normalised [-1, 1].
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
@pytest.mark.parametrize("env_id", ["lspi/DcMotorPendulum-v0", "lspi/CarOnHill-v0"])
def test_gymnasium_env_passes_check_env(env_id, gym):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    steps, truncated = 0, False
    while not truncated:
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        steps += 1
        if terminated:
            break
    assert steps <= env.spec.max_episode_steps
    env.close()


def test_gymnasium_env_reset_to_and_errors(gym):
    env = gym.make("lspi/DcMotorPendulum-v0")
    obs, _ = env.reset(options={"initial_state": [0.1, 0.2]})
    np.testing.assert_array_equal(obs, [0.1, 0.2])
    with pytest.raises(ValueError, match="initial_state"):
        env.reset(options={"initial_state": [0.1]})
    car = gym.make("lspi/CarOnHill-v0").unwrapped
    car.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        car.step(5)
    with pytest.raises(ValueError, match="task"):
        lspi.envs.FmuEnv(task="cartpole")


def test_agents_learn_through_gymnasium_env(gym):
    env = gym.make("lspi/DcMotorPendulum-v0")
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), M=2, mu0=0.5, seed=1)
    before = agent.evaluate(env, PENDULUM_S0, 50)
    agent.learn(env, 20, 150)
    assert len(agent.history) == 20
    assert agent.evaluate(env, PENDULUM_S0, 50) > before


def test_make_environment_errors():
    with pytest.raises(ValueError, match="task"):
        tasks.make_environment("cartpole")
    with pytest.raises(ValueError, match="backend"):
        tasks.make_environment("pendulum_swingup", backend="modelica")
    with pytest.raises(Exception, match="nope.fmu"):
        tasks.make_environment("pendulum_swingup", fmu="/tmp/nope.fmu")


@pytest.mark.parametrize("env_id,make_agent", [
    ("Pendulum-v1", lambda: lspi.Aolspi([0.2, 0.2, 5.0], action_range=(-2, 2), M=2, mu0=0.5, seed=2)),
    ("MountainCar-v0", lambda: lspi.Oklspi([0.05, 0.001, 0.5], actions=[0, 1, 2], mu0=0.5, seed=2)),
])
def test_agents_run_on_gymnasium_builtin_envs(env_id, make_agent, gym):
    """Any gymnasium Env with a Box observation and a 1-D Box or Discrete action space."""
    env = gym.make(env_id)
    agent = make_agent()
    agent.learn(env, 3, 60)
    assert len(agent.history) == 3 and agent.steps == sum(h["steps"] for h in agent.history)
    action, _ = agent.predict(env.reset(seed=0)[0])
    # predict's actions go straight into env.step: an int for Discrete, shape (1,) for a Box.
    assert env.action_space.contains(action.item() if agent.is_discrete else action.astype(np.float32))
    env.step(action.item() if agent.is_discrete else action)
