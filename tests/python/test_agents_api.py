"""The Python face of the agents: argument checking, saving, determinism, solvers, environments."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import lspi

SIGMA = [0.2, 50.0]


def make(kind: str, **kwargs):
    if kind == "aolspi":
        return lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2, **kwargs)
    if kind == "oklspi":
        return lspi.Oklspi(SIGMA + [0.1], actions=[-3, 0, 3], **kwargs)
    if kind == "continuous-oklspi":  # issue 14: OKLSPI over an action interval
        return lspi.Oklspi(SIGMA + [1.0], action_range=(-3, 3), **kwargs)
    return lspi.Olspi(SIGMA, grid=([-np.pi, -47], [np.pi, 47], [5, 5]), action_range=(-3, 3), M=2, **kwargs)


def feed(agent, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(n):
        s = rng.uniform([-np.pi, -47], [np.pi, 47])
        a = agent.act(s, 0.5)
        agent.update(s, a, -float(s @ s) * 0.01, s + rng.normal(0, [0.1, 1.0]), False)


KINDS = ["aolspi", "oklspi", "continuous-oklspi", "olspi"]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(
    "call,argument",
    [
        (lambda a: a.update([0.0, 0.0, 0.0], 0.0, 0.0, [0.0, 0.0]), "state"),
        (lambda a: a.update([0.0, 0.0], 0.0, 0.0, [0.0]), "next_state"),
        (lambda a: a.update([np.nan, 0.0], 0.0, 0.0, [0.0, 0.0]), "state"),
        (lambda a: a.update([0.0, np.inf], 0.0, 0.0, [0.0, 0.0]), "state"),
        (lambda a: a.update([0.0, 0.0], 0.0, 0.0, [np.nan, 0.0]), "next_state"),
        (lambda a: a.update([0.0, 0.0], 0.0, np.nan, [0.0, 0.0]), "reward"),
        (lambda a: a.update([0.0, 0.0], 0.0, -np.inf, [0.0, 0.0]), "reward"),
        (lambda a: a.update([0.0, 0.0], np.nan, 0.0, [0.0, 0.0]), "action"),
        (lambda a: a.update([0.0, 0.0], 3.5, 0.0, [0.0, 0.0]), "action"),
        (lambda a: a.greedy([0.0]), "state"),
        (lambda a: a.q([0.0, 0.0], 7.0), "action"),
        (lambda a: a.act([0.0, 0.0], 1.5), "epsilon"),
    ],
)
def test_bad_calls_raise_value_error_and_change_nothing(kind, call, argument):
    agent = make(kind)
    feed(agent, 40, 1)
    before = (agent.A.copy(), agent.b.copy(), agent.theta.copy(), agent.steps)
    with pytest.raises(ValueError, match=argument):
        call(agent)
    after = (agent.A, agent.b, agent.theta, agent.steps)
    for x, y in zip(before, after):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(
    "factory,argument",
    [
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), mu0=0.0), "mu0"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), mu0=1.2), "mu0"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), gamma=1.0), "gamma"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), gamma=-0.5), "gamma"),
        (lambda: lspi.Aolspi([0.2, 0.0], action_range=(-3, 3)), "sigma"),
        (lambda: lspi.Aolspi([0.2, -1.0], action_range=(-3, 3)), "sigma"),
        (lambda: lspi.Aolspi([0.2, np.nan], action_range=(-3, 3)), "sigma"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), M=-1), "M"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), M=99), "M"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), p_e=-0.1), "p_e"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), p_e=1.5), "p_e"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(3, -3)), "action_high"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), k_theta=0), "k_theta"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), beta=0.0), "beta"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), sparsification="other"), "sparsification"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), solver="cholesky"), "solver"),
        (lambda: lspi.Aolspi(SIGMA, action_range=(-3, 3), epsilon=1.5), "epsilon"),
        (lambda: lspi.Aolspi(SIGMA), "action_range"),
        (lambda: lspi.Oklspi([0.2], actions=[-3, 0, 3]), "sigma"),
        (lambda: lspi.Oklspi(SIGMA + [0.1], actions=[]), "actions"),
        (lambda: lspi.Oklspi(SIGMA + [0.1], actions=[1, 1]), "actions"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(3, 3)), "action_high"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(3, -3)), "action_high"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(np.nan, 3)), "action_low"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(-3, np.inf)), "action_high"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(-3,)), "action_range"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(-3, 3), actions=[-3, 3]), "actions"),
        (lambda: lspi.Oklspi(SIGMA + [1.0]), "actions"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(-3, 3), kernel="wendland"), "kernel"),
        (lambda: lspi.Oklspi(SIGMA + [1.0], action_range=(-3, 3), kernel="tapered", system="sparse"), "system"),
        (lambda: lspi.Oklspi([0.2], action_range=(-3, 3)), "sigma"),
        (lambda: lspi.Olspi(SIGMA, centers=np.zeros((4, 3)), action_range=(-1, 1)), "centers"),
        (lambda: lspi.Olspi(SIGMA, action_range=(-1, 1)), "centers"),
    ],
)
def test_bad_parameters_raise_value_error(factory, argument):
    with pytest.raises(ValueError, match=argument):
        factory()


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_run(kind):
    first, second, other = make(kind, seed=5), make(kind, seed=5), make(kind, seed=6)
    for agent in (first, second, other):
        feed(agent, 150, 2)
    np.testing.assert_array_equal(first.theta, second.theta)
    np.testing.assert_array_equal(first.A, second.A)
    assert not np.array_equal(first.b, other.b)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("solver", ["direct", "sherman-morrison"])
def test_save_load_and_pickle_round_trip(kind, solver, tmp_path):
    agent = make(kind, seed=3, solver=solver, beta=1.0)
    feed(agent, 120, 4)
    path = tmp_path / "agent.npz"
    agent.save(path)
    loaded = type(agent).load(path)
    unpickled = pickle.loads(pickle.dumps(agent))
    assert loaded.config == agent.config
    for copy in (loaded, unpickled):
        np.testing.assert_array_equal(copy.theta, agent.theta)
        np.testing.assert_array_equal(copy.b, agent.b)
        if kind != "olspi":
            np.testing.assert_array_equal(copy.dictionary, agent.dictionary)
    # Learning goes on exactly as it would have (same generator state, same matrices).
    for copy in (agent, loaded, unpickled):
        feed(copy, 60, 9)
    np.testing.assert_array_equal(loaded.theta, agent.theta)
    np.testing.assert_array_equal(unpickled.theta, agent.theta)
    assert lspi.load(path).__class__ is type(agent)


def test_load_rejects_foreign_files(tmp_path):
    bogus = tmp_path / "bogus.npz"
    np.savez(bogus, x=np.zeros(3))
    with pytest.raises(ValueError, match="path"):
        lspi.load(bogus)
    agent = make("aolspi")
    agent.save(tmp_path / "a.npz")
    with pytest.raises(ValueError, match="Oklspi"):
        lspi.Oklspi.load(tmp_path / "a.npz")


@pytest.mark.parametrize("kind", ["aolspi", "oklspi"])
def test_sherman_morrison_matches_direct_solve(kind):
    """Section 3.5: the recursive inverse gives the direct solve's theta, across growth."""
    direct = make(kind, beta=1.0, solver="direct")
    recursive = make(kind, beta=1.0, solver="sherman-morrison")
    rng = np.random.default_rng(8)
    for _ in range(1500):
        s = rng.uniform([-np.pi, -47], [np.pi, 47])
        a = float(rng.choice([-3.0, 0.0, 3.0]))
        s2 = s + rng.normal(0, [0.1, 1.0])
        r = -float(s @ s) * 0.01
        direct.update(s, a, r, s2, False)
        recursive.update(s, a, r, s2, False)
    assert direct.dictionary_size == recursive.dictionary_size > 20
    scale = np.abs(direct.theta).max()
    np.testing.assert_allclose(recursive.theta, direct.theta, rtol=1e-8, atol=1e-8 * scale)
    np.testing.assert_allclose(recursive.A, direct.A, rtol=1e-8, atol=1e-8 * np.abs(direct.A).max())
    assert recursive.failed_solves == 0


def test_predict_follows_stable_baselines_convention():
    agent = make("aolspi")
    feed(agent, 100, 3)
    action, state = agent.predict(np.array([0.1, 0.2]))
    assert state is None and action.shape == (1,)  # a 1-D Box action, ready for env.step
    assert action[0] == agent.greedy([0.1, 0.2])
    batch, _ = agent.predict(np.array([[0.1, 0.2], [1.0, -3.0]]))
    assert batch.shape == (2, 1)
    assert batch[1, 0] == agent.greedy([1.0, -3.0])
    noisy, _ = agent.predict(np.array([0.1, 0.2]), deterministic=False)
    assert -3 <= noisy[0] <= 3
    with pytest.raises(ValueError, match="observation"):
        agent.predict(np.zeros((2, 2, 2)))
    indexed = lspi.Aolspi(SIGMA, actions=[0, 1, 2])  # a Discrete(3) agent returns integers
    choice, _ = indexed.predict(np.array([0.1, 0.2]))
    assert choice.shape == () and choice.dtype.kind == "i"
    valued = lspi.Oklspi(SIGMA + [0.1], actions=[-0.5, 0.5])  # non-integer action values stay floats
    assert valued.predict(np.array([0.1, 0.2]))[0].dtype.kind == "f"


class _Walk:
    """A minimal gymnasium-style environment: a 1-D walk to the origin (no gymnasium import)."""

    def __init__(self, discrete: bool):
        import types

        self.observation_space = types.SimpleNamespace(shape=(2,))
        self.action_space = (types.SimpleNamespace(n=3) if discrete
                             else types.SimpleNamespace(shape=(1,), low=-1.0, high=1.0, dtype=np.float32))
        self.discrete = discrete
        self.t = 0

    def reset(self, seed=None, options=None):
        rng = np.random.default_rng(seed)
        self.x = np.array(options["initial_state"]) if options else rng.uniform(-1, 1, size=2)
        self.t = 0
        return self.x.copy(), {}

    def step(self, action):
        u = (int(action) - 1) if self.discrete else float(np.asarray(action).reshape(()))
        assert isinstance(action, int) if self.discrete else np.asarray(action).shape == (1,)
        self.x = np.clip(self.x + [0.1 * self.x[1], 0.1 * u], -2, 2)
        self.t += 1
        return self.x.copy(), -float(self.x @ self.x), bool(abs(self.x[0]) >= 2), self.t >= 30, {}


@pytest.mark.parametrize("discrete", [False, True])
def test_learns_on_gymnasium_style_env(discrete):
    env = _Walk(discrete)
    if discrete:
        agent = lspi.Aolspi([0.1, 0.1], actions=[0, 1, 2], mu0=0.5, seed=1)
    else:
        agent = lspi.Aolspi([0.1, 0.1], action_range=(-1, 1), M=2, mu0=0.5, seed=1)
    starts = np.array([[-0.8, 0.0], [0.8, 0.0], [0.5, -0.5]])
    before = agent.evaluate(env, starts, 30)
    agent.learn(env, 60, 40)
    after = agent.evaluate(env, starts, 30)
    assert len(agent.history) == 60
    # The env truncates at 30 steps (before the 40 asked for) or terminates at |x| = 2.
    assert all((h["steps"] == 30 and h["truncated"]) or (h["steps"] <= 30 and h["terminated"])
               for h in agent.history)
    assert any(h["truncated"] for h in agent.history)
    assert after > before


def test_learn_keeps_history_when_the_environment_fails():
    calls = {"n": 0}

    def step(x, u):
        calls["n"] += 1
        if calls["n"] > 250:
            raise RuntimeError("plant broke")
        return x * 0.9, -float(x @ x), False

    env = lspi.FunctionEnvironment(step, lambda rng: rng.uniform(-1, 1, size=2), 2)
    agent = lspi.Aolspi([0.1, 0.1], action_range=(-1, 1), seed=1)
    with pytest.raises(RuntimeError, match="plant broke"):
        agent.learn(env, 10, 100)
    assert len(agent.history) == 3  # the two finished trials are kept, and the broken one is recorded
    assert [h.get("error") for h in agent.history] == [None, None, "RuntimeError: plant broke"]
    assert agent.steps == 250 == sum(h["steps"] for h in agent.history)


def test_learn_callback_can_stop_and_argument_errors():
    env = lspi.FunctionEnvironment(lambda x, u: (x * 0.5, 0.0, False), lambda rng: np.zeros(2), 2)
    agent = lspi.Aolspi([0.1, 0.1], action_range=(-1, 1))
    agent.learn(env, 10, 5, callback=lambda a, rec: rec["trial"] < 3)  # trials count from 1
    assert [h["trial"] for h in agent.history] == [1, 2, 3]
    with pytest.raises(ValueError, match="trials"):
        agent.learn(env, 0, 5)
    with pytest.raises(ValueError, match="clock"):
        agent.learn(env, 1, 5, clock="wall")
    with pytest.raises(TypeError, match="env"):
        agent.learn(object(), 1, 5)
    with pytest.raises(TypeError, match="trials"):
        agent.learn(env, "2", 5)
    with pytest.raises(ValueError, match="steps_per_trial"):
        agent.learn(env, 1, 2.5)
    wrong = lspi.FunctionEnvironment(lambda x, u: (x, 0.0, False), lambda rng: np.zeros(3), 3)
    with pytest.raises(ValueError, match="env"):
        agent.learn(wrong, 1, 5)


def test_reserve_keeps_results_and_capacity():
    reserved, plain = make("aolspi", seed=2), make("aolspi", seed=2)
    reserved.reserve(300)
    capacity = reserved._agent.capacity
    feed(reserved, 200, 6)
    feed(plain, 200, 6)
    assert reserved._agent.capacity == capacity >= 3 * 300
    np.testing.assert_array_equal(reserved.theta, plain.theta)
    with pytest.raises(ValueError, match="entries"):
        reserved.reserve(-1)


@pytest.mark.parametrize("kwargs,error,argument", [
    (dict(gamma="0.9"), TypeError, "gamma"), (dict(seed=-1), ValueError, "seed"), (dict(seed=1.5), ValueError, "seed"),
    (dict(k_theta=2.5), ValueError, "k_theta"), (dict(k_theta=None), TypeError, "k_theta"),
    (dict(solver=None), TypeError, "solver"), (dict(mu0=None), TypeError, "mu0"),
    (dict(sparsification=None), TypeError, "sparsification"), (dict(p_e="1"), TypeError, "p_e"),
])
def test_wrong_parameter_types_are_named(kwargs, error, argument):
    with pytest.raises(error, match=argument):
        lspi.Aolspi(SIGMA, action_range=(-3, 3), **kwargs)


def test_numpy_scalar_parameters_save(tmp_path):
    agent = lspi.Aolspi(SIGMA, action_range=(np.float32(-3), np.float64(3)), M=np.int64(2), gamma=np.float32(0.9),
                        k_theta=np.int64(3), seed=np.int64(3), mu0=np.float64(0.5))
    feed(agent, 20, 1)
    agent.save(tmp_path / "a.npz")
    assert lspi.load(tmp_path / "a.npz").config == agent.config


@pytest.mark.parametrize("content", [b"garbage", b"PK\x03\x04truncated"])
def test_load_rejects_corrupt_files(tmp_path, content):
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="not a valid lspi agent file"):
        lspi.load(path)


def test_reading_a_sherman_morrison_agent_changes_nothing():
    """Inspection works on copies: reading A or A^{-1} mid-run leaves the run bit for bit as it was."""
    watched, quiet = make("aolspi", solver="sherman-morrison", beta=1.0), make("aolspi", solver="sherman-morrison", beta=1.0)
    for k in range(6):
        feed(watched, 37, k)
        feed(quiet, 37, k)
        _ = watched.A, watched.A_inverse
    np.testing.assert_array_equal(watched.theta, quiet.theta)
    np.testing.assert_array_equal(watched.A_inverse, quiet.A_inverse)


def test_other_threads_cannot_touch_an_agent_while_it_learns():
    import threading

    started, tried, errors = threading.Event(), threading.Event(), []

    def step(x, u):
        started.set()
        tried.wait(10)  # the loop stays inside this step until the reader has made its attempt
        return x * 0.9, -float(x @ x), False

    env = lspi.FunctionEnvironment(step, lambda rng: rng.uniform(-1, 1, size=2), 2)
    agent = lspi.Aolspi([0.1, 0.1], action_range=(-1, 1), seed=1, solver="sherman-morrison")

    def reader():
        started.wait(10)
        try:
            _ = agent.A_inverse
        except RuntimeError as error:
            errors.append(str(error))
        finally:
            tried.set()

    thread = threading.Thread(target=reader)
    thread.start()
    agent.learn(env, 30, 100, callback=lambda a, rec: (thread.join(0.001), a.theta)[0] is None)
    thread.join(10)
    assert errors and "another thread" in errors[0]
    _ = agent.A_inverse  # fine again once learn() has returned


@pytest.mark.parametrize("factory,argument", [
    (lambda: lspi.Aolspi([0.2, 50.0], action_range=(-1e308, 1e308)), "action_range"),
    (lambda: lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), beta=1e-310, solver="sherman-morrison"), "beta"),
    (lambda: lspi.Aolspi([0.2, 1e-320], action_range=(-3, 3)), "sigma"),
    (lambda: lspi.Olspi([1, 1, 1], grid=([0, 0, 0], [1, 1, 1], [2**21] * 3), action_range=(-3, 3)), "counts"),
    (lambda: lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), k_theta=2**31), "k_theta"),
    (lambda: lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), M=10**30), "M"),
    (lambda: lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), mu0=0, sparsification="ald"), "mu0"),
])
def test_parameters_that_would_overflow_are_refused(factory, argument):
    """Found by the hostile review of issue 8: each was accepted and gave NaN, inf or a crash."""
    with pytest.raises(ValueError, match=argument):
        factory()


def test_update_and_reserve_refuse_loose_types():
    agent = make("aolspi")
    with pytest.raises(TypeError, match="terminal"):
        agent.update([0.0, 0.0], 0.0, 0.0, [0.0, 0.0], "no")
    with pytest.raises(ValueError, match="entries"):
        agent.reserve(2.5)
    assert agent.steps == 0


def test_absurd_sizes_are_value_errors_naming_the_bytes():
    """Issue 15: reserve(100000) and a grid that cannot fit are ValueErrors naming the argument and
    the bytes they would need, not MemoryError "std::bad_alloc"; the agent is unchanged."""
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    for entries in (100_000, 10**12):
        with pytest.raises(ValueError, match=r"entries: .* GB"):
            agent.reserve(entries)
    assert agent.dictionary_size == 0
    agent.reserve(50)
    box = ([-1.0, -1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="grid: .* GB"):
        lspi.Olspi(state_box=box, width=0.1, grid=(*box, [400, 400]), action_range=(-1, 1))


def test_an_olspi_grid_that_cannot_fit_is_refused_before_it_is_built():
    """The review: rbf_grid built every centre (tens of GB) before the basis check refused it. The
    refusal now names `grid` (the check before the centres are built), not `counts` or `basis`."""
    box = ([-1.0, -1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="grid: .* GB"):
        lspi.Olspi(state_box=box, width=0.1, grid=(*box, [32768, 32768]), action_range=(-1, 1))


@pytest.mark.parametrize("call", ["evaluate", "score", "learn", "population"])
def test_ctrl_c_reaches_a_long_evaluation(call):
    """The reviews: a long evaluation in C++ (GIL released) ignored Ctrl-C until it ended. It now
    stops within 1024 steps of the signal: the plant's clock shows how far it got."""
    import signal

    from lspi.tasks import make_environment, score

    env = make_environment("pendulum_swingup")
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=1)
    steps = 10**8  # 35 x 10^8 steps for evaluate: minutes if it were not interrupted

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    try:
        with pytest.raises(KeyboardInterrupt):
            if call == "evaluate":
                agent.evaluate(env, np.zeros((35, 2)), steps)
            elif call == "learn":  # one trial of 10^8 steps (the fuzzer found it could not be stopped)
                agent.learn(env, 1, steps)
            elif call == "population":
                population = lspi.WidthPopulation.from_env(env, widths=[0.1, 0.2], seed=2)
                population.learn(env, 1, steps)
            else:
                task = lspi.tasks.declare_task(([-1.0, -1.0], [1.0, 1.0]), np.zeros((3, 2)), steps)
                score(agent, lspi.tasks.fmu_environment(lspi.plants.path("dc_motor_pendulum"),
                                                        lspi.tasks.PLANTS["dc_motor_pendulum"], task))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    if call in ("evaluate", "learn", "population"):
        assert env.simulator.time < 0.005 * steps / 10  # far from the end of even the first start


def test_the_gaussian_sum_argmax_flushes_far_terms_as_the_kernel_does():
    """Terms beyond exp(-708) are 0, as in the kernel (kernel.hpp): the result does not depend on
    the number of entries (the vectorised exp clamps, the scalar one goes subnormal) and the value
    is the sum the agent's q gives, 0 here; a tie goes to the lower end."""
    from lspi import _core

    for n in (1, 4, 8, 17):
        assert _core.gaussian_sum_argmax(np.zeros(n), -np.ones(n), 1.0, 40.0, 41.0) == (40.0, 0.0)
