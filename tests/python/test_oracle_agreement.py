"""The C++ agents against the independent NumPy oracle (tests/oracle), fed the same transitions.

A, b, theta and the dictionary must agree to 1e-10 relative across dictionary growth, with and
without extrapolation, for several trust radii and every sparsification rule.
"""

from __future__ import annotations

import numpy as np
import pytest

import lspi
from oracle import lspi_oracle as oracle

PENDULUM_LOW = np.array([-np.pi, -15 * np.pi])
PENDULUM_HIGH = -PENDULUM_LOW
RTOL = 1e-10


def transitions(seed: int, n: int, actions=None, low=-3.0, high=3.0, terminal_rate=0.05):
    """A random stream of pendulum-sized transitions; s' near s so that TD couples entries."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        s = rng.uniform(PENDULUM_LOW, PENDULUM_HIGH)
        a = float(rng.choice(actions)) if actions is not None else float(rng.uniform(low, high))
        s_next = s + rng.normal(0.0, [0.3, 3.0])
        r = float(-5 * s[0] ** 2 - 0.1 * s[1] ** 2 - a * a)
        yield s, a, r, s_next, bool(rng.uniform() < terminal_rate)


def assert_close(actual, expected, what):
    actual = np.asarray(actual)
    expected = np.asarray(expected)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = max(np.max(np.abs(expected)), 1e-300) if expected.size else 1.0
    np.testing.assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * scale, err_msg=what)


def compare(agent, reference, stream, checkpoints=(1, 7, 40, 120, 250)):
    grew = False
    for t, (s, a, r, s2, term) in enumerate(stream, start=1):
        agent.update(s, a, r, s2, term)
        reference.update(s, a, r, s2, term)
        if t in checkpoints:
            assert_close(agent.A, reference.A, f"A at step {t}")
            assert_close(agent.b, reference.b, f"b at step {t}")
            assert_close(agent.theta, reference.theta, f"theta at step {t}")
            if hasattr(reference, "dictionary"):
                assert_close(agent.dictionary, reference.dictionary, f"dictionary at step {t}")
                grew = grew or agent.dictionary_size > 1
    return grew


@pytest.mark.parametrize("rule,threshold", [("coherence", 0.5), ("ald", 0.3), ("babel", 3.0)])
@pytest.mark.parametrize("p_e", [0.0, 0.1, 0.28, 0.5, 1.0])
def test_aolspi_matches_oracle(rule, threshold, p_e):
    sigma = [0.2, 50.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    agent = lspi.Aolspi(sigma, action_range=(-3, 3), M=2, mu0=threshold, sparsification=rule, p_e=p_e, **kwargs)
    reference = oracle.OracleAolspi(np.array(sigma), oracle.ChebyshevActions(-3, 3, 2), rule=rule,
                                    threshold=threshold, p_e=p_e, **kwargs)
    assert compare(agent, reference, transitions(11, 250))
    assert agent.dictionary_size == len(reference.dictionary) > 5


@pytest.mark.parametrize("M", [0, 1, 3, 4])
def test_aolspi_other_degrees_match_oracle(M):
    sigma = [0.3, 40.0]
    agent = lspi.Aolspi(sigma, action_range=(-2, 1), M=M, mu0=0.6, p_e=0.7, gamma=0.9, beta=0.5, k_theta=3)
    reference = oracle.OracleAolspi(np.array(sigma), oracle.ChebyshevActions(-2, 1, M), gamma=0.9, beta=0.5,
                                    k_theta=3, rule="coherence", threshold=0.6, p_e=0.7)
    assert compare(agent, reference, transitions(5, 200, low=-2, high=1))


def test_aolspi_discrete_action_basis_matches_oracle():
    values = [-3.0, 0.0, 3.0]
    agent = lspi.Aolspi([0.2, 50.0], actions=values, mu0=0.5, p_e=1.0, gamma=0.95, beta=1.0, k_theta=5)
    reference = oracle.OracleAolspi(np.array([0.2, 50.0]), oracle.DiscreteActions(values), gamma=0.95, beta=1.0,
                                    k_theta=5, rule="coherence", threshold=0.5, p_e=1.0)
    assert compare(agent, reference, transitions(3, 250, actions=values))


@pytest.mark.parametrize("rule,threshold", [("coherence", 0.5), ("ald", 0.3), ("babel", 3.0)])
@pytest.mark.parametrize("p_e", [0.0, 0.5, 1.0])
def test_oklspi_matches_oracle(rule, threshold, p_e):
    sigma = [0.2, 50.0, 0.1]
    values = [-3.0, 0.0, 3.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    agent = lspi.Oklspi(sigma, actions=values, mu0=threshold, sparsification=rule, p_e=p_e, **kwargs)
    reference = oracle.OracleOklspi(np.array(sigma), oracle.DiscreteActions(values), rule=rule,
                                    threshold=threshold, p_e=p_e, **kwargs)
    assert compare(agent, reference, transitions(17, 250, actions=values))
    assert agent.dictionary_size > 5


@pytest.mark.parametrize("continuous", [True, False])
def test_olspi_matches_oracle(continuous):
    sigma = [0.2, 50.0]
    centers = oracle.rbf_grid(PENDULUM_LOW, PENDULUM_HIGH, [5, 4])
    values = [-3.0, 0.0, 3.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    if continuous:
        agent = lspi.Olspi(sigma, grid=(PENDULUM_LOW, PENDULUM_HIGH, [5, 4]), action_range=(-3, 3), M=2, **kwargs)
        actions = oracle.ChebyshevActions(-3, 3, 2)
    else:
        agent = lspi.Olspi(sigma, grid=(PENDULUM_LOW, PENDULUM_HIGH, [5, 4]), actions=values, **kwargs)
        actions = oracle.DiscreteActions(values)
    np.testing.assert_array_equal(agent.centers, centers)
    reference = oracle.OracleOlspi(centers, np.array(sigma), actions, **kwargs)
    compare(agent, reference, transitions(23, 250, actions=None if continuous else values))


def test_greedy_and_q_match_oracle_after_learning():
    sigma = [0.2, 50.0]
    agent = lspi.Aolspi(sigma, action_range=(-3, 3), M=2, mu0=0.5, gamma=0.95, beta=1.0, k_theta=5)
    reference = oracle.OracleAolspi(np.array(sigma), oracle.ChebyshevActions(-3, 3, 2), gamma=0.95, beta=1.0,
                                    k_theta=5, rule="coherence", threshold=0.5, p_e=1.0)
    compare(agent, reference, transitions(29, 200))
    rng = np.random.default_rng(1)
    for _ in range(50):
        s = rng.uniform(PENDULUM_LOW, PENDULUM_HIGH)
        a = float(rng.uniform(-3, 3))
        assert agent.greedy(s) == pytest.approx(reference.greedy(s), abs=1e-9)
        assert agent.q(s, a) == pytest.approx(reference.q(s, a), rel=1e-10, abs=1e-10 * np.abs(reference.theta).max())


def test_frozen_dictionary_aolspi_equals_olspi_on_that_grid():
    """Section 3.4: once D stops growing, AOLSPI is OLSPI on the dictionary as grid.

    After a warm-up, states are drawn close to dictionary points, so coherence (18) admits none
    and the dictionary is fixed. From the same A, b, theta, AOLSPI and an OLSPI whose RBF centres
    are that dictionary must then produce the same A, b and theta on the same transitions.
    """
    sigma = [0.2, 50.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    aolspi = lspi.Aolspi(sigma, action_range=(-3, 3), M=2, mu0=0.3, **kwargs)
    for s, a, r, s2, term in transitions(31, 300, terminal_rate=0.0):
        aolspi.update(s, a, r, s2, term)
    dictionary = aolspi.dictionary
    assert len(dictionary) > 10
    olspi = lspi.Olspi(sigma, centers=dictionary, action_range=(-3, 3), M=2, **kwargs)
    olspi._agent.restore_system(aolspi.A, aolspi.b, aolspi.theta, aolspi.steps)

    rng = np.random.default_rng(7)
    for _ in range(300):
        s = dictionary[rng.integers(len(dictionary))] + rng.normal(0.0, [0.01, 0.1])
        a = float(rng.uniform(-3, 3))
        s2 = rng.uniform(PENDULUM_LOW, PENDULUM_HIGH)
        r = float(-5 * s[0] ** 2 - 0.1 * s[1] ** 2 - a * a)
        aolspi.update(s, a, r, s2, False)
        olspi.update(s, a, r, s2, False)
    assert aolspi.dictionary_size == len(dictionary)
    assert_close(aolspi.A, olspi.A, "A")
    assert_close(aolspi.b, olspi.b, "b")
    assert_close(aolspi.theta, olspi.theta, "theta")


@pytest.mark.parametrize("p_e", [0.0, 1.0])
def test_aolspi_zero_start_matches_oracle(p_e):
    """A_start="zero" (Table 3, line 3): A = 0 and A_new = 0 without extrapolation; the oracle is the
    same agent with beta = 0, skipping solves of a singular A as the core does."""
    sigma = [0.2, 50.0]
    agent = lspi.Aolspi(sigma, action_range=(-3, 3), M=2, mu0=0.5, p_e=p_e, gamma=0.95, k_theta=5, A_start="zero")
    reference = oracle.OracleAolspi(np.array(sigma), oracle.ChebyshevActions(-3, 3, 2), rule="coherence",
                                    threshold=0.5, p_e=p_e, gamma=0.95, beta=0.0, k_theta=5)
    # Without extrapolation (p_e = 0) A stays close to singular (new blocks start at 0), so theta is
    # ill-conditioned and rounding (LAPACK against Eigen) reaches 1e-7 in A after about 200 steps,
    # through greedy actions; the checkpoints stop before that there.
    checkpoints = (1, 7, 40, 120, 250) if p_e > 0 else (1, 7, 40, 120)
    assert compare(agent, reference, transitions(12, checkpoints[-1]), checkpoints=checkpoints)
    assert agent.failed_solves > 0  # the early solves of the singular A were skipped
    # With extrapolation the grown blocks are not empty and A becomes regular; without it every
    # new entry adds a zero block, and while the dictionary grows no solve succeeds (so theta
    # stays 0 in both implementations).
    assert np.any(agent.theta != 0.0) == (p_e > 0)
    with pytest.raises(ValueError, match="direct solver"):
        lspi.Aolspi(sigma, action_range=(-3, 3), A_start="zero", solver="sherman-morrison")
    with pytest.raises(ValueError, match="A_start"):
        lspi.Aolspi(sigma, action_range=(-3, 3), A_start="one")


@pytest.mark.parametrize("kernel,rule,threshold,p_e", [("wendland", "coherence", 0.5, 0.28),
                                                       ("tapered", "coherence", 0.5, 1.0),
                                                       ("wendland", "ald", 0.3, 0.0)])
def test_aolspi_compact_kernels_match_oracle(kernel, rule, threshold, p_e):
    # Radius 2.5 widths: most of the dictionary is outside the support of a state's kernel vector.
    sigma = [0.2, 50.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    agent = lspi.Aolspi(sigma, action_range=(-3, 3), M=2, mu0=threshold, sparsification=rule, p_e=p_e,
                        kernel=kernel, kernel_radius=2.5, **kwargs)
    reference = oracle.OracleAolspi(np.array(sigma), oracle.ChebyshevActions(-3, 3, 2), rule=rule,
                                    threshold=threshold, p_e=p_e, kernel=kernel, radius=2.5, **kwargs)
    # The oracle's ALD rebuilds and solves the Gram matrix at every step: a shorter stream for it.
    steps = 120 if rule == "coherence" else 60
    assert compare(agent, reference, transitions(11, steps), checkpoints=(1, 7, 40, 60, 120))
    assert agent.dictionary_size == len(reference.dictionary) > 5
    w = reference.kernel_vector(np.array([0.3, 2.0]))
    assert 0 < np.count_nonzero(w) < w.size  # the stream exercised the cut-off


@pytest.mark.parametrize("kernel", ["tapered"])
def test_oklspi_compact_kernels_match_oracle(kernel):
    sigma = [0.3, 40.0, 4.0]
    values = [-3.0, 0.0, 3.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    agent = lspi.Oklspi(sigma, actions=values, mu0=0.5, sparsification="coherence", p_e=0.5, kernel=kernel,
                        kernel_radius=2.0, **kwargs)
    reference = oracle.OracleOklspi(np.array(sigma), oracle.DiscreteActions(values), rule="coherence", threshold=0.5,
                                    p_e=0.5, kernel=kernel, radius=2.0, **kwargs)
    assert compare(agent, reference, transitions(5, 120, actions=values), checkpoints=(1, 7, 40, 120))


def test_compact_kernel_values_match_oracle():
    rng = np.random.default_rng(4)
    for d in (1, 2, 4, 5):
        sigma = rng.uniform(0.2, 3.0, d)
        points = rng.normal(0.0, 2.0, (300, d))
        x = rng.normal(0.0, 1.0, d)
        for cls, fn in ((lspi._core.WendlandKernel, oracle.wendland_kernel),
                        (lspi._core.TaperedGaussianKernel, oracle.tapered_kernel)):
            k = cls(sigma, 1.7)
            np.testing.assert_allclose(k.similarities(points, x), fn(points, x, sigma, 1.7), rtol=1e-13, atol=1e-15)
            assert k(x, x) == 1.0


@pytest.mark.parametrize("rule,threshold,p_e", [("coherence", 0.5, 1.0), ("coherence", 0.5, 0.0)])
def test_continuous_oklspi_matches_oracle(rule, threshold, p_e):
    """Continuous-action OKLSPI (issue 14): features, growth and TD update with the greedy next
    action over the interval, against the oracle's grid-and-root greedy; A, b, theta to 1e-8."""
    sigma = [0.2, 50.0, 1.0]
    kwargs = dict(gamma=0.95, beta=1.0, k_theta=5)
    agent = lspi.Oklspi(sigma, action_range=(-3, 3), mu0=threshold, sparsification=rule, p_e=p_e, **kwargs)
    reference = oracle.OracleContinuousOklspi(np.array(sigma), -3.0, 3.0, rule=rule, threshold=threshold, p_e=p_e,
                                              **kwargs)
    checks = 0
    for t, (s, a, r, s2, term) in enumerate(transitions(29, 120), start=1):
        agent.update(s, a, r, s2, term)
        reference.update(s, a, r, s2, term)
        if t in (1, 7, 40, 80, 120):
            for name in ("A", "b", "theta"):
                expected = getattr(reference, name)
                np.testing.assert_allclose(getattr(agent, name), expected, rtol=1e-8,
                                           atol=1e-8 * np.max(np.abs(expected)), err_msg=f"{name} at step {t}")
            np.testing.assert_allclose(agent.dictionary, reference.dictionary, rtol=1e-12, atol=0)
            probe = s2
            assert agent.greedy(probe) == pytest.approx(reference.greedy(probe), abs=1e-7)
            checks += 1
    assert checks == 5 and agent.dictionary_size > 10
