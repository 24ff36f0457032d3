"""One agent, two threads (issue 8, item 3). learn, evaluate and score release the GIL while the C++
loop runs, and the C++ agent is not thread-safe. A second learn/evaluate/score, or any use of the agent
from another thread, raises RuntimeError; the agent stays consistent and keeps learning afterwards.

The review's reproduction was two threads calling agent.learn on one AOLSPI agent: both failed with
"invalid similarities: expected length 20, got 21" and left a dictionary and a TD system of
different sizes."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.tasks import make_environment


# The hand-shake of run_two: once the first thread's loop has set `inside`, its next plant step
# (hold()) blocks until the second thread has made its attempt, so the attempt always meets a loop
# that is still running, however the machine schedules the two threads.
_HANDSHAKE: dict = {"first": None, "inside": None, "done": None}


def hold() -> None:
    h = _HANDSHAKE
    if (h["first"] == threading.get_ident() and h["inside"] is not None and h["inside"].is_set()
            and not h["done"].is_set()):
        h["done"].wait(20)


def slow_env(pause: float = 0.0, inside: threading.Event | None = None) -> lspi.FunctionEnvironment:
    """A plant whose step sleeps `pause` s (so a loop on it lasts) and sets `inside` once it runs."""
    def step(x, u):
        if inside is not None:
            inside.set()
        hold()
        if pause:
            time.sleep(pause)
        return 0.9 * x + 0.05 * u, -float(x @ x), False

    return lspi.FunctionEnvironment(step, lambda rng: rng.uniform(-1, 1, size=2), 2)


def consistent(agent) -> bool:
    """The invariant item 1 protects: |D| P features, and learning still works."""
    ok = agent.feature_count == agent.dictionary_size * 3
    agent.update([0.1, 0.2], 0.0, -1.0, [0.1, 0.1], False)
    return ok and agent.feature_count == agent.dictionary_size * 3


def run_two(first, second, inside: threading.Event | None = None):
    """Runs `first(inside)` and `second(inside)` in two threads, `second` once `first` has set
    `inside` (from inside its loop: a callback or a plant step)."""
    outcomes: dict = {}
    inside = inside or threading.Event()
    done = threading.Event()

    def wrap(name, call):
        if name == "first":
            _HANDSHAKE.update(first=threading.get_ident(), inside=inside, done=done)
        try:
            call(inside)
            outcomes[name] = "ok"
        except RuntimeError as error:
            outcomes[name] = f"RuntimeError: {error}"
        finally:
            if name == "second":
                done.set()

    a = threading.Thread(target=wrap, args=("first", first))
    b = threading.Thread(target=wrap, args=("second", lambda _: (inside.wait(20), second(inside))))
    a.start()
    b.start()
    a.join(120)
    b.join(120)
    _HANDSHAKE.update(first=None, inside=None, done=None)
    return outcomes


def test_two_threads_learning_on_one_agent():
    agent = lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), seed=1)
    env1, env2 = slow_env(0.0005), slow_env(0.0005)

    def first(inside):
        agent.learn(env1, 20, 50, callback=lambda a, rec: inside.set())

    outcomes = run_two(first, lambda _: agent.learn(env2, 5, 50))
    assert outcomes["first"] == "ok"
    assert outcomes["second"].startswith("RuntimeError") and "learn() is running" in outcomes["second"]
    assert len(agent.history) == 20
    assert consistent(agent)


@pytest.mark.parametrize("query", [
    lambda a: a.theta, lambda a: a.greedy([0.0, 0.0]), lambda a: a.update([0, 0], 0.0, 0.0, [0, 0]),
    lambda a: a.save("/nonexistent/never-written.npz"), lambda a: a.evaluate(slow_env(), np.zeros((2, 2)), 5),
])
def test_other_threads_are_refused_while_learn_runs(query):
    agent = lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), seed=2)
    env = slow_env(0.0005)
    outcomes = run_two(lambda inside: agent.learn(env, 10, 50, callback=lambda a, rec: inside.set()),
                       lambda _: query(agent))
    assert outcomes["first"] == "ok"
    assert outcomes["second"].startswith("RuntimeError"), outcomes
    assert consistent(agent)


def test_concurrent_evaluate_and_score_of_one_agent_are_refused():
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=3)
    env = make_environment("pendulum_swingup", backend="native")
    agent.learn(env, 2, 100)
    states = np.tile([[np.pi, 0.0]], (400, 1))

    def long_evaluate(inside):
        agent.evaluate(slow_env(0.0002, inside), np.zeros((200, 2)), 50)

    outcomes = run_two(long_evaluate, lambda _: agent.evaluate(env, states, 50))
    assert outcomes["first"] == "ok" and outcomes["second"].startswith("RuntimeError"), outcomes
    outcomes = run_two(long_evaluate, lambda _: lspi.tasks.score(agent, env))
    assert outcomes["first"] == "ok" and outcomes["second"].startswith("RuntimeError"), outcomes
    # Afterwards evaluation works and is deterministic.
    assert agent.evaluate(env, states[:5], 50) == agent.evaluate(env, states[:5], 50)


def test_core_agents_are_guarded_too():
    """Directly on lspi._core (no Python lock): a second loop or a query during a loop is refused by
    the bindings, which mark the agent in use before they release the GIL."""
    agent = lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), seed=4)
    core = agent._agent
    schedule = _core.ExplorationSchedule(0.5, 0.05, 200)

    def long_learn(inside):
        _core.learn(core, slow_env(0.0005, inside), 4, 100, schedule)

    outcomes = run_two(long_learn, lambda _: _core.learn(core, slow_env(), 1, 10, schedule))
    assert outcomes["first"] == "ok" and "in use: learn()" in outcomes["second"], outcomes
    outcomes = run_two(long_learn, lambda _: core.theta)
    assert outcomes["first"] == "ok" and "in use: learn()" in outcomes["second"], outcomes
    # One environment serves one loop too: a second agent on the same env is refused.
    other = lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), seed=5)._agent
    inside = threading.Event()
    shared = slow_env(0.0005, inside)
    outcomes = run_two(lambda _: _core.learn(core, shared, 4, 100, schedule),
                       lambda _: _core.learn(other, shared, 1, 10, schedule), inside)
    assert outcomes["first"] == "ok" and "in use: learn()" in outcomes["second"], outcomes
    assert core.feature_count == core.dictionary_size * 3


def test_an_environment_callback_cannot_reenter_its_agent():
    """A Python environment that calls its own agent from inside the loop gets a RuntimeError, not a
    half-updated agent (the loop is between act and update at that moment)."""
    agent = lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), seed=6)

    def step(x, u):
        agent.greedy(x)  # re-entry from the loop thread
        return 0.9 * x, 0.0, False

    env = lspi.FunctionEnvironment(step, lambda rng: rng.uniform(-1, 1, size=2), 2)
    with pytest.raises(RuntimeError, match="in use"):
        agent.learn(env, 1, 10)
    assert consistent(agent)


def test_a_simulator_shared_by_two_environments_serves_one_loop():
    """The hostile review drove one FMU instance from two threads through two TaskEnvironments
    (a silently wrong score, spurious FmuErrors). The loops mark the simulator too."""
    class Holding(_core.Simulator):  # a plant that lets run_two's second thread in mid-loop
        def __init__(self, inside):
            super().__init__()
            self.inside, self.x = inside, np.zeros(2)

        def state_dim(self):
            return 2

        def set_state(self, state):
            self.x = np.asarray(state, dtype=float).copy()

        def step(self, action):
            self.inside.set()
            hold()
            self.x = 0.9 * self.x
            return self.x.copy()

    task = _core.PendulumSwingup()
    a = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=7)
    b = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=8)
    states = np.tile([[np.pi, 0.0]], (5, 1))
    inside = threading.Event()
    simulator = Holding(inside)
    env1, env2 = _core.TaskEnvironment(task, simulator), _core.TaskEnvironment(task, simulator)
    outcomes = run_two(lambda _: a.evaluate(env1, states, 20), lambda _: b.evaluate(env2, states, 20), inside)
    assert outcomes["first"] == "ok" and "in use: evaluate()" in outcomes["second"], outcomes
    inside.clear()
    outcomes = run_two(lambda _: a.evaluate(env1, states, 20), lambda _: env1.step(0.0), inside)
    assert "in use: evaluate()" in outcomes["second"], outcomes


def test_one_gymnasium_env_serves_one_loop():
    gym = pytest.importorskip("gymnasium")
    import lspi.envs  # noqa: F401

    class Holding(gym.Wrapper):
        def step(self, action):
            hold()
            return self.env.step(action)

    env = Holding(gym.make("lspi/DcMotorPendulum-v0"))
    a = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=9)
    b = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=10)
    inside = threading.Event()
    outcomes = run_two(lambda _: a.learn(env, 30, 150, callback=lambda ag, rec: inside.set()),
                       lambda _: b.learn(env, 2, 150), inside)
    assert outcomes["first"] == "ok" and "in use: learn()" in outcomes["second"], outcomes
    assert all(h["steps"] == 150 for h in a.history)  # no trial cut short by the other agent's steps


def test_one_gymnasium_env_serves_one_vector_loop():
    """The vector agents' gym adapter is one per env too (issue 14's review): a second loop on the
    same env is refused instead of interleaving its steps with the first one's."""
    gym = pytest.importorskip("gymnasium")
    import lspi.envs  # noqa: F401
    from lspi.vector_agents import VectorAolspi

    class Holding(gym.Wrapper):
        def step(self, action):
            inside.set()
            hold()
            return self.env.step(action)

    inside = threading.Event()
    env = Holding(gym.make("lspi/TwoLinkArm-v0"))
    box = dict(action_low=[-1.5, -1.0], action_high=[1.5, 1.0], M=2)
    a = VectorAolspi([1.0] * 4, seed=9, **box)
    b = VectorAolspi([1.0] * 4, seed=10, **box)
    outcomes = run_two(lambda _: a.learn(env, 3, 50), lambda _: b.learn(env, 1, 50), inside)
    assert outcomes["first"] == "ok" and "in use" in outcomes["second"], outcomes
    assert all(h["steps"] == 50 for h in a.history) and b.steps == 0


def _attempts_from_another_thread(calls):
    """Runs each of `calls` on a new thread (while the caller, a loop's callback, waits) and
    returns what each raised (None if it returned)."""
    outcomes = []

    def attempt(call):
        try:
            call()
            outcomes.append(None)
        except Exception as error:  # noqa: BLE001 - the outcome is the test's subject
            outcomes.append(error)

    for call in calls:
        worker = threading.Thread(target=attempt, args=(call,))
        worker.start()
        worker.join(30)
    return outcomes


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_a_callable_reward_environment_guards_what_it_wraps(backend):
    """Review of issue 12 (HIGH): during learn on an environment with a Python reward, another
    thread could step the wrapped task environment's simulator, reset it or change its plant (on
    the fmpy host also the FmuPlant itself) and corrupt the trajectory, unrefused. Now the loop
    marks the wrapped objects too; only the wrapper's own calls (from its callbacks) pass."""
    from lspi import plants, tasks

    spec = tasks.PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))
    task = tasks.declare_task(([-1.0, -1.0], [1.0, 1.0]), np.zeros((1, 2)), 20, state_weights=[1.0, 0.1],
                              action_weight=0.1, allowed_box=([-10.0, -100.0], [10.0, 100.0]))
    holder: dict = {}

    def reward(s, a, n, t):
        if "outcomes" not in holder:  # once, from inside the running loop
            inner = holder["env"].environment
            simulator = inner.simulator
            calls = [lambda: simulator.set_state(np.zeros(2)), lambda: simulator.step(1.0),
                     lambda: inner.step(1.0), lambda: inner.reset(3)]
            if backend == "fmpy":
                calls += [lambda: simulator.plant.step(1.0), lambda: simulator.plant.reset()]
            holder["outcomes"] = _attempts_from_another_thread(calls)
        return -float(s @ s)

    env = tasks.fmu_environment(plants.path("dc_motor_pendulum"), spec, task, backend=backend, reward=reward)
    holder["env"] = env
    agent = lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.0, 3.0], seed=2)
    agent.learn(env, 2, 20)  # the loop's own calls (the wrapper's step and reset) pass
    assert agent.steps > 0
    outcomes = holder["outcomes"]
    assert all(isinstance(o, RuntimeError) and "in use" in str(o) for o in outcomes), outcomes
    # and once the loop has returned, the wrapped objects serve other callers again
    env.environment.simulator.set_state(np.zeros(2))
    env.environment.reset(4)


def test_two_threads_on_one_fmu_plant_are_refused_not_interleaved():
    """Review of issue 12 (HIGH, older): an FmuPlant stepped from two threads interleaved its FMU
    calls ("currentCommunicationPoint differs from the FMU's time"); now the second is refused."""
    from lspi.plants import FmuPlant, path

    plant = FmuPlant(path("dc_motor_pendulum"), ["u"], ["alpha", "alpha_dot"])
    plant.reset()
    inside, release = threading.Event(), threading.Event()
    original = plant._res  # any attribute read inside step would do; hold the lock from a thread instead

    def hold_the_plant():
        with plant._exclusive_lock:
            inside.set()
            release.wait(20)

    holder = threading.Thread(target=hold_the_plant)
    holder.start()
    inside.wait(20)
    try:
        for call in (lambda: plant.step(1.0), lambda: plant.reset(), lambda: plant.set_parameters({})):
            with pytest.raises(RuntimeError, match="another thread"):
                call()
    finally:
        release.set()
        holder.join(20)
    assert original is plant._res
    assert np.all(np.isfinite(plant.step(1.0)))  # and it serves callers again
