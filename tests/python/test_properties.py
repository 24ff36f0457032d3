"""Issue 15, property tests (hypothesis): over random valid parameters and transition streams, the
invariants the paper's algorithms promise hold -- the coherence dictionary stays below mu0 (checked
with the NumPy oracle's kernel (34)), the sizes of A, b and theta follow |D| and M, greedy actions
stay in the action set, save/load continues bit for bit, and a refused call changes nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lspi
from oracle import lspi_oracle as oracle

# Deterministic examples (derandomize) and no example database: a CI run is reproducible and
# leaves no files behind; a local run with --hypothesis-seed explores further.
SETTINGS = settings(max_examples=30, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def agents_and_streams(draw):
    kind = draw(st.sampled_from(["aolspi", "oklspi", "olspi"]))
    solver = draw(st.sampled_from(["direct", "sherman-morrison"]))
    seed = draw(st.integers(0, 2**32 - 1))
    d = draw(st.integers(1, 3))
    sigma = [draw(st.floats(0.01, 2.0)) for _ in range(d)]
    mu0 = draw(st.floats(0.1, 0.95))
    k_theta = draw(st.integers(1, 7))
    if kind == "aolspi":
        M = draw(st.integers(1, 4))
        agent = lspi.Aolspi(sigma, action_range=(-1.0, 1.0), M=M, mu0=mu0, k_theta=k_theta, seed=seed, solver=solver)
    elif kind == "oklspi":
        agent = lspi.Oklspi(sigma + [draw(st.floats(0.1, 2.0))], actions=[-1.0, 0.0, 1.0], mu0=mu0,
                            k_theta=k_theta, seed=seed, solver=solver)
    else:
        box = ([-1.0] * d, [1.0] * d)
        agent = lspi.Olspi(state_box=box, width=0.3, grid=(*box, [3] * d), action_range=(-1.0, 1.0),
                           M=draw(st.integers(1, 3)), k_theta=k_theta, seed=seed, solver=solver)
    n = draw(st.integers(1, 60))
    rng = np.random.default_rng(seed)
    states = rng.uniform(-1.5, 1.5, (n, d))
    next_states = np.clip(states + rng.normal(0, 0.2, (n, d)), -1.5, 1.5)
    if kind == "oklspi":
        actions = rng.choice([-1.0, 0.0, 1.0], n)
    else:
        actions = rng.uniform(-1.0, 1.0, n)
    rewards = rng.uniform(-10, 10, n)
    terminals = rng.random(n) < 0.05
    return kind, agent, (states, actions, rewards, next_states, terminals), mu0


def feed(agent, stream, start=0):
    states, actions, rewards, next_states, terminals = stream
    for i in range(start, len(rewards)):
        agent.update(states[i], actions[i], rewards[i], next_states[i], bool(terminals[i]))


@SETTINGS
@given(agents_and_streams())
def test_dictionary_sizes_and_greedy_actions_keep_their_invariants(case):
    kind, agent, stream, mu0 = case
    feed(agent, stream)
    theta, A, b = agent.theta, agent.A, agent.b
    n = agent.feature_count
    assert theta.shape == (n,) and b.shape == (n,) and A.shape == (n, n)
    assert np.isfinite(theta).all() and np.isfinite(A).all()
    if kind != "olspi":
        D = np.asarray(agent.dictionary)
        terms = 1 if kind == "oklspi" else agent.config["M"] + 1
        assert n == len(D) * terms
        sigma = np.asarray(agent._agent.sigma)
        for i in range(1, len(D)):  # coherence (18): every entry below mu0 against the ones before it
            assert oracle.gaussian_kernel(D[:i], D[i], sigma).max() <= mu0 + 1e-12
        # ... and exactly the points the rule admits: the stream replayed through the oracle's (18),
        # so that a rule too strict (refusing points below mu0) fails as well as one too loose
        states, actions = stream[0], stream[1]
        expected: list = []
        for i in range(len(actions)):
            x = np.r_[states[i], actions[i]] if kind == "oklspi" else states[i]
            w = oracle.gaussian_kernel(np.array(expected).reshape(-1, x.size), x, sigma)
            if oracle.coherence_accepts(w, mu0):
                expected.append(x)
        assert np.array_equal(D, np.array(expected).reshape(-1, D.shape[1]))
    for s in np.random.default_rng(1).uniform(-3, 3, (20, stream[0].shape[1])):
        a = agent.greedy(s)
        if kind == "oklspi":
            assert a in (-1.0, 0.0, 1.0)
        else:
            assert -1.0 <= a <= 1.0


@SETTINGS
@given(case=agents_and_streams())
def test_save_and_load_continue_bit_for_bit(tmp_path_factory, case):
    kind, agent, stream, _ = case
    half = len(stream[2]) // 2
    states, actions, rewards, next_states, terminals = stream
    first = (states[:half], actions[:half], rewards[:half], next_states[:half], terminals[:half])
    feed(agent, first)
    path = tmp_path_factory.mktemp("agents") / "agent.lspi"
    agent.save(path)
    loaded = lspi.load(path)
    assert np.array_equal(loaded.theta, agent.theta)
    feed(agent, stream, half)
    feed(loaded, stream, half)
    assert np.array_equal(loaded.theta, agent.theta) and loaded.steps == agent.steps


@SETTINGS
@given(agents_and_streams(), st.sampled_from(["reward", "state", "next_state", "action"]),
       st.sampled_from([math.nan, math.inf, -math.inf]))
def test_a_refused_update_changes_nothing(case, where, bad):
    kind, agent, stream, _ = case
    feed(agent, stream)
    before = (agent.theta.copy(), agent.A.copy(), agent.b.copy(), agent.steps, agent.feature_count)
    s, a, r, s2 = stream[0][0].copy(), float(stream[1][0]), float(stream[2][0]), stream[3][0].copy()
    if where == "reward":
        r = bad
    elif where == "state":
        s[0] = bad
    elif where == "next_state":
        s2[-1] = bad
    else:
        a = bad
    with pytest.raises(ValueError):
        agent.update(s, a, r, s2, False)
    after = (agent.theta, agent.A, agent.b, agent.steps, agent.feature_count)
    assert all(np.array_equal(x, y) for x, y in zip(before[:3], after[:3])) and before[3:] == after[3:]
