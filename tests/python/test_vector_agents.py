"""Vector-valued continuous actions (issue 14): the agents against the NumPy oracle for d_a = 2,
d_a = 1 against the scalar agents, the Python and gymnasium environments, the parallel-instances
baseline, and bad input."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.vector_agents import ParallelInstances, VectorAolspi, VectorOlspi
from lspi.vector_environments import VectorEnvironment
from oracle import lspi_oracle as oracle

LOW = np.array([-2.0, -0.5])
HIGH = np.array([1.0, 0.5])


def transitions(seed, n, low, high, k_theta):
    """Random transitions in a 2-D state box. The first k_theta are terminal: until the first
    policy improvement theta = 0, every action is a greedy one, and which one a maximiser returns
    is a tie-breaking convention, not the equations; a terminal next state needs no greedy action."""
    rng = np.random.default_rng(seed)
    for t in range(n):
        s = rng.uniform([-1.0, -1.0], [1.0, 1.0])
        a = rng.uniform(low, high)
        s2 = s + rng.normal(0.0, 0.2, 2)
        r = float(-s @ s - 0.1 * a @ a)
        yield s, a, r, s2, bool(t < k_theta or rng.uniform() < 0.05)


def assert_close(actual, expected, what, rtol=1e-8):
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape, what
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * max(np.abs(expected).max(), 1e-300),
                               err_msg=what)


@pytest.mark.parametrize("basis,M", [("total_degree", 2), ("tensor", 1)])
def test_vector_aolspi_matches_the_oracle(basis, M):
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=4)
    agent = VectorAolspi([0.1, 0.1], action_low=LOW, action_high=HIGH, M=M, basis=basis, mu0=0.6, p_e=0.5,
                         **kwargs)
    reference = oracle.OracleAolspi(np.array([0.1, 0.1]), oracle.VectorChebyshevActions(LOW, HIGH, M, basis),
                                    rule="coherence", threshold=0.6, p_e=0.5, **kwargs)
    for t, (s, a, r, s2, term) in enumerate(transitions(3, 100, LOW, HIGH, 4), start=1):
        agent.update(s, a, r, s2, term)
        reference.update(s, a, r, s2, term)
        if t in (1, 30, 100):
            assert_close(agent.dictionary, reference.dictionary, f"dictionary at {t}")
            assert_close(agent.A, reference.A, f"A at {t}")
            assert_close(agent.b, reference.b, f"b at {t}")
            assert_close(agent.theta, reference.theta, f"theta at {t}")
    assert agent.dictionary_size > 10
    s = np.array([0.2, -0.3])
    assert_close(agent.greedy(s), reference.greedy(s), "greedy action", rtol=1e-7)


def test_vector_olspi_matches_the_oracle():
    centers = oracle.rbf_grid([-1.0, -1.0], [1.0, 1.0], [3, 3])
    agent = VectorOlspi([0.2, 0.2], centers=centers, action_low=LOW, action_high=HIGH, M=2, gamma=0.9, beta=0.5,
                        k_theta=3)
    reference = oracle.OracleOlspi(centers, [0.2, 0.2], oracle.VectorChebyshevActions(LOW, HIGH, 2, "total_degree"),
                                   gamma=0.9, beta=0.5, k_theta=3)
    for s, a, r, s2, term in transitions(8, 80, LOW, HIGH, 3):
        agent.update(s, a, r, s2, term)
        reference.update(s, a, r, s2, term)
    assert agent.feature_count == 9 * 6  # 9 RBFs x the 6 terms of total degree <= 2 in 2 variables
    assert_close(agent.A, reference.A, "A")
    assert_close(agent.theta, reference.theta, "theta")


def test_one_action_variable_is_the_scalar_aolspi_bit_for_bit():
    kwargs = dict(mu0=0.6, p_e=0.7, gamma=0.9, beta=0.5, k_theta=3, seed=4)
    scalar = lspi.Aolspi([0.1, 0.1], action_range=(-2.0, 1.0), M=3, **kwargs)
    vector = VectorAolspi([0.1, 0.1], action_low=[-2.0], action_high=[1.0], M=3, basis="tensor", **kwargs)
    for s, a, r, s2, term in transitions(1, 120, LOW[:1], HIGH[:1], 0):
        assert scalar.act(s, 0.4) == vector.act(s, 0.4)[0]
        scalar.update(s, float(a[0]), r, s2, term)
        vector.update(s, a, r, s2, term)
    assert np.array_equal(scalar.theta, vector.theta)
    assert np.array_equal(scalar.dictionary, vector.dictionary)


class Planar(VectorEnvironment):
    """s' = clip(s + 0.1 a), r = -|s'|^2: a Python plant with two inputs."""

    def __init__(self, agent=None):
        super().__init__()
        self.state = np.zeros(2)
        self.agent = agent
        self.seen = []

    def state_dim(self):
        return 2

    def action_dim(self):
        return 2

    def reset(self, seed):
        self.state = np.random.default_rng(seed).uniform(-1.0, 1.0, 2)
        return self.state

    def reset_to(self, initial_state):
        self.state = np.array(initial_state, dtype=float)
        return self.state

    def step(self, action):
        self.seen.append(np.array(action))
        if self.agent is not None:
            self.agent.greedy(self.state)  # the agent is the loop's: refused
        self.state = np.clip(self.state + 0.1 * np.asarray(action), -1.0, 1.0)
        return self.state, float(-self.state @ self.state), False, False


def test_learns_on_a_python_vector_environment_and_on_a_gymnasium_box():
    agent = VectorOlspi([0.15, 0.15], grid=([-1, -1], [1, 1], [5, 5]), action_low=[-1, -1], action_high=[1, 1],
                        M=2, gamma=0.95, epsilon=0.5, epsilon_min=0.1, seed=2)
    env = Planar()
    start = np.array([[0.8, 0.8]])
    still = -1.28 * 20
    assert agent.learn(env, 40, 30) is agent
    assert len(agent.history) == 40 and agent.steps == 1200
    seen = np.array(env.seen)
    assert seen.shape == (1200, 2) and np.all(seen >= -1.0) and np.all(seen <= 1.0)
    assert agent.evaluate(env, start, 20) > 0.5 * still
    action, _ = agent.predict(np.array([[0.5, 0.5], [-0.5, 0.2]]))
    assert action.shape == (2, 2)
    np.testing.assert_array_equal(action[1], agent.greedy([-0.5, 0.2]))
    assert agent.predict(np.zeros((0, 2)))[0].shape == (0, 2)  # an empty batch keeps its action axis
    with pytest.raises(ValueError, match="observation"):
        agent.predict(np.zeros((1, 1, 2)))
    with pytest.raises(ValueError, match="observation"):  # an empty batch of the wrong width too
        agent.predict(np.zeros((0, 3)))

    class Gym(gym.Env):
        observation_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float64)
        action_space = gym.spaces.Box(-1.0, 1.0, (2,), dtype=np.float64)

        def reset(self, seed=None, options=None):
            super().reset(seed=seed)
            self.s = (np.asarray(options["initial_state"], dtype=float) if options
                      else self.np_random.uniform(-1.0, 1.0, 2))
            return self.s.copy(), {}

        def step(self, action):
            assert action.shape == (2,)
            self.s = np.clip(self.s + 0.1 * action, -1.0, 1.0)
            return self.s.copy(), float(-self.s @ self.s), False, False, {}

    assert agent.evaluate(Gym(), start, 20) == agent.evaluate(env, start, 20)
    wide = VectorOlspi([0.15, 0.15], grid=([-1, -1], [1, 1], [2, 2]), action_low=[-2, -1], action_high=[1, 1])
    with pytest.raises(ValueError, match="env"):
        wide.learn(Gym(), 1, 1)


def test_the_agent_is_refused_from_inside_its_own_loop():
    agent = VectorOlspi([0.2, 0.2], grid=([-1, -1], [1, 1], [2, 2]), action_low=[-1, -1], action_high=[1, 1])
    with pytest.raises(RuntimeError, match="in use|running"):
        agent.learn(Planar(agent), 1, 3)


def test_parallel_instances_learn_each_from_its_own_action_variable():
    def scalar(i):
        return lspi.Aolspi([0.1, 0.1], action_range=(LOW[i], HIGH[i]), M=2, gamma=0.9, seed=i)

    baseline = ParallelInstances([scalar(0), scalar(1)])
    alone = [scalar(0), scalar(1)]
    for s, a, r, s2, term in transitions(5, 60, LOW, HIGH, 0):
        baseline.update(s, a, r, s2, term)
        for i in range(2):
            alone[i].update(s, float(a[i]), r, s2, term)
    for i in range(2):
        assert np.array_equal(baseline.agents[i].theta, alone[i].theta)
    s = np.array([0.1, 0.4])
    assert np.array_equal(baseline.greedy(s), [alone[0].greedy(s), alone[1].greedy(s)])
    batch, _ = baseline.predict(np.stack([s, -s]))
    np.testing.assert_array_equal(batch, [baseline.greedy(s), baseline.greedy(-s)])
    assert baseline.predict(np.zeros((0, 2)))[0].shape == (0, 2)
    baseline.learn(Planar(), 3, 10)
    assert len(baseline.history) == 3 and baseline.agents[0].steps == 60 + 30
    assert np.isfinite(baseline.evaluate(Planar(), np.array([[0.5, 0.5]]), 10))
    with pytest.raises(ValueError, match="action"):
        baseline.update(s, [0.0], 0.0, s)


def test_bad_input_names_the_argument():
    agent = VectorAolspi([0.1, 0.1], action_low=LOW, action_high=HIGH, M=2)
    s = np.zeros(2)
    with pytest.raises(ValueError, match="action: expected a vector of length 2"):
        agent.update(s, [0.0, 0.0, 0.0], 0.0, s)
    with pytest.raises(ValueError, match="action: expected finite"):
        agent.update(s, [np.nan, 0.0], 0.0, s)
    with pytest.raises(ValueError, match="action: expected an action inside the box"):
        agent.update(s, [0.0, 0.9], 0.0, s)
    assert agent.steps == 0
    with pytest.raises(ValueError, match="action_low"):
        VectorAolspi([0.1, 0.1], action_low=np.zeros(4), action_high=np.ones(4))
    with pytest.raises(ValueError, match="action_high"):
        VectorAolspi([0.1, 0.1], action_low=[0.0, 1.0], action_high=[1.0, 1.0])
    with pytest.raises(ValueError, match="degree"):
        VectorAolspi([0.1, 0.1], action_low=LOW, action_high=HIGH, M=7)
    with pytest.raises(ValueError, match="basis"):
        VectorAolspi([0.1, 0.1], action_low=LOW, action_high=HIGH, basis="sparse")
    with pytest.raises(ValueError, match="grid"):
        VectorOlspi([1.0, 1.0], grid=([0, 0], [1, 1], [1024, 1024]), action_low=np.zeros(3), action_high=np.ones(3),
                    M=6, basis="tensor")
    with pytest.raises(ValueError, match="basis"):
        _core.VectorActions(LOW, HIGH, 2, "cubic")


@pytest.mark.parametrize("solver", ["direct", "sherman-morrison"])
def test_saved_loaded_and_pickled_agents_continue_bit_for_bit(tmp_path, solver):
    agent = VectorAolspi([0.2, 0.2], action_low=[-1, -1], action_high=[1, 1], M=2, mu0=0.5, gamma=0.95, seed=6,
                         epsilon=0.5, solver=solver)
    agent.learn(Planar(), 3, 20)
    path = tmp_path / "agent.lspi"
    agent.save(path)
    loaded = VectorAolspi.load(path)
    copied = pickle.loads(pickle.dumps(agent))
    core, texts = _core.load_vector_agent(str(path))  # the C++ reader of what Python wrote
    assert texts["python.class"] == "VectorAolspi" and core.dictionary_size == agent.dictionary_size
    assert loaded.history == agent.history and len(copied.history) == 3
    for other in (loaded, copied):
        assert np.array_equal(other.dictionary, agent.dictionary)
    for a in (agent, loaded, copied):
        a.learn(Planar(), 2, 20)
    assert np.array_equal(loaded.theta, agent.theta) and np.array_equal(copied.theta, agent.theta)
    with pytest.raises(ValueError, match="actions.kind"):
        lspi.load(path)
    with pytest.raises(ValueError, match="not an VectorOlspi"):
        VectorOlspi.load(path)


class _Point(VectorEnvironment):
    """A 2-input planar point: s' = s + 0.1 a, reward -|s|^2; raises at the step ``fail_at``, or
    returns ``garbage`` as its step result from that step (by default it raises KeyError)."""

    def __init__(self, fail_at=None, garbage=KeyError):
        super().__init__()
        self.s, self.n, self.fail_at, self.garbage = np.zeros(2), 0, fail_at, garbage

    def state_dim(self):
        return 2

    def action_dim(self):
        return 2

    def reset(self, seed):
        self.s = np.random.default_rng(seed).uniform(-1, 1, 2)
        return self.s.copy()

    def reset_to(self, initial_state):
        self.s = np.asarray(initial_state, dtype=float).copy()
        return self.s.copy()

    def step(self, action):
        self.n += 1
        if self.fail_at is not None and self.n >= self.fail_at:
            if self.garbage is KeyError:
                raise KeyError("the plant broke")
            return self.garbage
        self.s = self.s + 0.1 * np.asarray(action)
        return self.s.copy(), float(-self.s @ self.s), False, False


def _agent(**kwargs):
    return VectorAolspi([0.3, 0.3], action_low=[-1.0, -1.0], action_high=[1.0, 1.0], M=2, seed=1, **kwargs)


def test_a_failing_trial_keeps_the_finished_trials_records_and_its_own():
    agent = _agent()
    with pytest.raises(KeyError):
        agent.learn(_Point(fail_at=25), 3, 10)
    assert [h["steps"] for h in agent.history] == [10, 10, 4]
    assert agent.history[-1]["error"].startswith("KeyError") and sum(h["steps"] for h in agent.history) == agent.steps


@pytest.mark.parametrize("garbage, message", [
    ((np.zeros(2), "x", False, False), "reward returned by VectorEnvironment.step: expected a real number"),
    ((np.zeros(2), 1j, False, False), "reward returned by VectorEnvironment.step: expected a real number"),
    ((np.zeros(2), 0.0, "no", False), "terminated returned by VectorEnvironment.step: expected True or False"),
    ((["a", "b"], 0.0, False, False), "state returned by VectorEnvironment.step: expected an array"),
    (None, "VectorEnvironment.step: expected a tuple"),
])
def test_garbage_from_a_python_vector_environment_is_a_value_error_naming_it(garbage, message):
    with pytest.raises(ValueError, match=message):
        _agent().learn(_Point(fail_at=3, garbage=garbage), 1, 10)


def test_parallel_instances_refuse_a_bad_component_before_any_instance_learns():
    agents = [lspi.Olspi([0.5, 0.5], grid=([-1, -1], [1, 1], [3, 3]), action_range=(-1.5, 1.5), seed=1),
              lspi.Olspi([0.5, 0.5], grid=([-1, -1], [1, 1], [3, 3]), action_range=(-1.0, 1.0), seed=2)]
    parallel = ParallelInstances(agents)
    with pytest.raises(ValueError, match=r"action: expected component 1 in \[-1, 1\]"):
        parallel.update(np.zeros(2), [0.5, 1.2], 0.0, np.zeros(2))
    assert [a.steps for a in agents] == [0, 0]
    with pytest.raises(ValueError, match="distinct agents"):
        ParallelInstances([agents[0], agents[0]])
    with pytest.raises(ValueError, match="initial_states"):
        parallel.evaluate(_Point(), np.zeros((0, 2)), 5)
    with pytest.raises(ValueError, match="steps"):
        parallel.evaluate(_Point(), np.zeros((1, 2)), 0)


def test_an_agent_box_wider_than_the_arms_task_is_refused_before_the_first_step():
    from lspi.two_link_arm import make_arm_environment

    env = make_arm_environment()
    wide = VectorOlspi([1.0] * 4, grid=([-3, -5, -3, -5], [3, 5, 3, 5], [2] * 4), action_low=[-3, -3],
                       action_high=[3, 3], M=2)
    with pytest.raises(ValueError, match="env: its task's action box"):
        wide.learn(env, 2, 10)
    assert wide.steps == 0 and wide.history == []
    parallel = ParallelInstances([lspi.Aolspi([1.0] * 4, action_range=(-3.0, 3.0), seed=1),
                                  lspi.Aolspi([1.0] * 4, action_range=(-1.0, 1.0), seed=2)])
    with pytest.raises(ValueError, match="env: its task's action box"):
        parallel.learn(env, 1, 5)
    with pytest.raises(ValueError, match="initial_state: expected a state inside the task's state box"):
        env.reset_to(np.array([1e300, 0.0, 0.0, 0.0]))


def test_the_agents_actions_are_a_copy_that_a_running_loop_does_not_write():
    agent = _agent()
    actions = agent._agent.actions
    coefficients = np.random.default_rng(0).normal(size=actions.basis_size)
    before = actions.greedy(coefficients)[0]
    agent.learn(_Point(), 2, 20)  # the agent's own greedy steps use its own scratch
    np.testing.assert_array_equal(actions.greedy(coefficients)[0], before)


def test_a_vector_file_whose_python_records_disagree_with_its_agent_is_refused(tmp_path):
    import json

    from lspi.vector_agents import load

    agent = _agent()
    agent.learn(_Point(), 1, 10)
    path = tmp_path / "v.lspi"
    for records, message in (
            ({"python.class": "VectorOlspi", "python.config": json.dumps(agent.config)}, "does not match the file's agent"),
            ({"python.class": "VectorAolspi", "python.config": json.dumps({**agent.config, "M": 3})}, "M = 3 does not match"),
            ({"python.class": "VectorAolspi", "python.config": json.dumps({**agent.config, "action_high": [2, 2]})},
             "action_high"),
            ({"python.class": "VectorAolspi", "python.config": "{bad"}, "not valid JSON"),
            ({"python.class": "VectorAolspi", "python.config": json.dumps(agent.config),
              "python.history": json.dumps({"a": 1})}, "python.history")):
        _core.save_vector_agent(agent._agent, str(path), records)
        with pytest.raises(ValueError, match=message):
            load(path)
    _core.save_vector_agent(agent._agent, str(path), {})  # as C++ writes it: the class from the file
    loaded = load(path)
    assert type(loaded) is VectorAolspi and loaded.config["A_start"] == "beta"
    np.testing.assert_array_equal(loaded.theta, agent.theta)
