"""Self-checks of the NumPy oracle against independent expectations (hand computations, brute
force, closed forms). Each test can fail if the oracle deviates from the paper or
docs/conventions.md."""

import math

import numpy as np
import pytest

from .lspi_oracle import (
    ChebyshevActions,
    DiscreteActions,
    OracleAolspi,
    OracleOklspi,
    OracleOlspi,
    ald_delta,
    babel_accepts,
    chebyshev_greedy,
    chebyshev_values,
    coherence_accepts,
    exploration_epsilon,
    extrapolate_new_entries,
    gaussian_kernel,
    rbf_grid,
    trust_region,
)

E2 = math.exp(-2.0)  # k between points at distance 2, unit variance
EH = math.exp(-0.5)  # k between points at distance 1, unit variance


# ------------------------------------------------------------------------------------------
# Kernel, grid, schedule
# ------------------------------------------------------------------------------------------

def test_gaussian_kernel_hand_values():
    X = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, -1.0]])
    y = np.array([1.0, 0.0])
    sigma = np.array([2.0, 0.5])
    # (x - y)^2 / sigma summed: [1/2 + 0, 0 + 4/0.5, 4/2 + 1/0.5] = [0.5, 8, 4]
    expected = np.exp(-0.5 * np.array([0.5, 8.0, 4.0]))
    np.testing.assert_allclose(gaussian_kernel(X, y, sigma), expected, rtol=0, atol=1e-15)
    assert gaussian_kernel(X, X[1], sigma)[1] == 1.0
    assert gaussian_kernel(np.empty((0, 2)), y, sigma).shape == (0,)


def test_rbf_grid_c_order():
    g = rbf_grid([0.0, -1.0], [1.0, 1.0], [2, 3])
    expected = np.array([
        [0.0, -1.0], [0.0, 0.0], [0.0, 1.0],
        [1.0, -1.0], [1.0, 0.0], [1.0, 1.0],
    ])
    np.testing.assert_array_equal(g, expected)
    assert rbf_grid([-2.0], [2.0], 5).tolist() == [[-2.0], [-1.0], [0.0], [1.0], [2.0]]


def test_exploration_epsilon():
    assert exploration_epsilon(0, 0.95, 0.05, 20) == pytest.approx(0.95)
    # t = 7.5 of horizon 20: 1 - 7.5 / 15 = 0.5
    assert exploration_epsilon(7.5, 0.9, 0.05, 20) == pytest.approx(0.45)
    assert exploration_epsilon(15, 0.95, 0.05, 20) == pytest.approx(0.05)
    assert exploration_epsilon(19, 0.95, 0.05, 20) == pytest.approx(0.05)
    assert exploration_epsilon(14, 0.95, 0.0, 20) == pytest.approx(0.95 / 15)


# ------------------------------------------------------------------------------------------
# (b) Chebyshev values, (a) Chebyshev greedy
# ------------------------------------------------------------------------------------------

def test_chebyshev_values_match_cosine_form():
    rng = np.random.default_rng(1)
    for x in np.concatenate([rng.uniform(-1, 1, 50), [-1.0, 0.0, 1.0]]):
        T = chebyshev_values(x, 10)
        j = np.arange(11)
        np.testing.assert_allclose(T, np.cos(j * np.arccos(x)), rtol=0, atol=1e-12)
    assert chebyshev_values(0.3, 0).tolist() == [1.0]
    np.testing.assert_allclose(chebyshev_values(0.5, 3), [1.0, 0.5, -0.5, -1.0], atol=1e-15)


def _poly(c, x):
    """sum_j c_j cos(j arccos x), independent of the oracle's recurrence."""
    j = np.arange(len(c))
    return np.cos(np.outer(np.arccos(x), j)) @ np.asarray(c)


@pytest.mark.parametrize("M", range(7))
def test_chebyshev_greedy_matches_dense_grid(M):
    rng = np.random.default_rng(100 + M)
    grid = np.linspace(-1.0, 1.0, 100001)
    h = grid[1] - grid[0]
    for _ in range(40):
        c = rng.normal(size=M + 1)
        a_star = chebyshev_greedy(c)
        assert -1.0 <= a_star <= 1.0
        if M == 0:
            assert a_star == 0.0
            continue
        q_grid = _poly(c, grid)
        q_star = _poly(c, [a_star])[0]
        # never worse than any grid point, and not better than the grid by more than a
        # first-order step (Lipschitz bound of the polynomial times h/2)
        lip = np.sum(np.abs(c) * np.arange(M + 1) ** 2)
        assert q_star >= q_grid.max() - 1e-12
        assert q_star <= q_grid.max() + lip * h / 2 + 1e-12
        # location: if the near-optimal grid points form one cluster, a_star is inside it
        near = grid[q_grid >= q_grid.max() - 1e-7]
        if near.max() - near.min() < 0.05:
            assert near.min() - 2 * h <= a_star <= near.max() + 2 * h


def test_chebyshev_greedy_tie_rules():
    assert chebyshev_greedy([3.0]) == 0.0           # M = 0
    assert chebyshev_greedy([1.5, 0.0, 0.0]) == 0.0  # constant in the action
    assert chebyshev_greedy([0.0, 0.0, 0.0]) == 0.0  # theta = 0
    assert chebyshev_greedy([0.0, 1.0]) == 1.0
    assert chebyshev_greedy([0.0, -1.0]) == -1.0
    # T_2: Q(-1) = Q(+1) = 1 > Q(0) = -1: the first candidate (-1) wins
    assert chebyshev_greedy([0.0, 0.0, 1.0]) == -1.0
    # -T_2: maximum at the interior root 0
    assert abs(chebyshev_greedy([0.0, 0.0, -1.0])) < 1e-15
    # T_3 = 4x^3 - 3x: local max at x = -1/2 (value 1) and endpoint +1 (value 1), -1 gives -1.
    # interior candidate -1/2 comes before +1, so it wins the tie
    a = chebyshev_greedy([0.0, 0.0, 0.0, 1.0])
    assert abs(a + 0.5) < 1e-12


def test_chebyshev_actions_scaling():
    acts = ChebyshevActions(-2.0, 6.0, 2)
    assert acts.size == 3
    assert acts.scale(-2.0) == -1.0 and acts.scale(6.0) == 1.0 and acts.scale(2.0) == 0.0
    np.testing.assert_allclose(acts.basis(4.0), [1.0, 0.5, -0.5], atol=1e-15)
    assert acts.greedy([0.0, 0.0, 0.0]) == 2.0   # middle of the interval
    assert acts.greedy([0.0, 1.0, 0.0]) == 6.0
    assert acts.greedy([0.0, -1.0, 0.0]) == -2.0


def test_discrete_actions():
    acts = DiscreteActions([-4.0, 0.0, 4.0])
    assert acts.size == 3
    assert acts.basis(4.0).tolist() == [0.0, 0.0, 1.0]
    assert acts.greedy([1.0, 3.0, 3.0]) == 0.0  # tie -> first
    assert acts.greedy([0.0, 0.0, 0.0]) == -4.0
    with pytest.raises(ValueError):
        acts.basis(1.0)


# ------------------------------------------------------------------------------------------
# OLSPI (fixed basis)
# ------------------------------------------------------------------------------------------

def test_olspi_layout_td_and_solve_count():
    centers = np.array([[0.0], [2.0]])
    acts = ChebyshevActions(-1.0, 1.0, 1)  # abar = a, psi = [1, a]
    ag = OracleOlspi(centers, [1.0], acts, gamma=0.5, beta=0.1, k_theta=2)
    np.testing.assert_array_equal(ag.A, 0.1 * np.eye(4))
    # state-major: [k1*1, k1*a, k2*1, k2*a]
    np.testing.assert_allclose(ag.features([0.0], 0.5), [1.0, 0.5, E2, 0.5 * E2], atol=1e-15)

    # step 1: theta = 0 -> pi(s') = middle = 0 -> psi = [1, 0]
    ag.update([0.0], 0.5, 1.0, [2.0], False)
    u = np.array([1.0, 0.5, E2, 0.5 * E2])
    v = u - 0.5 * np.array([E2, 0.0, 1.0, 0.0])
    A1 = 0.1 * np.eye(4) + np.outer(u, v)
    b1 = u * 1.0
    np.testing.assert_allclose(ag.A, A1, atol=1e-14)
    np.testing.assert_allclose(ag.b, b1, atol=1e-14)
    assert np.all(ag.theta == 0.0)  # first solve after the 2nd update

    # step 2: terminal, then solve
    ag.update([2.0], -1.0, -1.0, [0.0], True)
    u2 = np.array([E2, -E2, 1.0, -1.0])
    A2 = A1 + np.outer(u2, u2)
    b2 = b1 - u2
    np.testing.assert_allclose(ag.A, A2, atol=1e-14)
    np.testing.assert_allclose(A2 @ ag.theta, b2, atol=1e-12)
    # q and greedy use the state-major theta
    phi_s = np.array([1.0, E2])
    c = np.array([phi_s @ ag.theta[[0, 2]], phi_s @ ag.theta[[1, 3]]])
    assert ag.q([0.0], 0.3) == pytest.approx(c[0] + 0.3 * c[1], abs=1e-12)
    assert ag.greedy([0.0]) == (1.0 if c[1] > 0 else -1.0)


# ------------------------------------------------------------------------------------------
# (d) sparsification decisions
# ------------------------------------------------------------------------------------------

def test_coherence_and_babel_decisions():
    sig = [1.0]
    # duplicate point -> w = 1 -> not added by coherence (mu0 <= 1 strict) nor Babel (mu0 < 1)
    for rule in ("coherence", "babel", "ald"):
        thr = {"coherence": 0.9, "babel": 0.9, "ald": 1e-3}[rule]
        ag = OracleAolspi(sig, ChebyshevActions(-1, 1, 1), 0.9, 0.1, 10, rule, thr, 1.0)
        assert ag.update([0.0], 0.0, 0.0, [0.0], True) is True   # empty dictionary accepts
        assert ag.update([0.0], 0.0, 0.0, [0.0], True) is False  # identical point
        assert ag.update([50.0], 0.0, 0.0, [0.0], True) is True  # far point
        assert ag.dictionary.tolist() == [[0.0], [50.0]]

    # dictionary {0, 3}, point 1.5: w = exp(-1.125) = 0.3247 twice, sum 0.649
    w = gaussian_kernel(np.array([[0.0], [3.0]]), [1.5], sig)
    assert coherence_accepts(w, 0.5) and not babel_accepts(w, 0.5)
    for rule, added in (("coherence", True), ("babel", False)):
        ag = OracleAolspi(sig, ChebyshevActions(-1, 1, 1), 0.9, 0.1, 10, rule, 0.5, 1.0)
        for s in (0.0, 3.0, 1.5):
            ag.update([s], 0.0, 0.0, [s], True)
        assert ag.dictionary.shape[0] == (3 if added else 2)

    # boundary: w = exp(-0.5) exactly equal to the threshold
    w = gaussian_kernel(np.array([[0.0]]), [1.0], sig)
    assert w[0] == EH
    assert not coherence_accepts(w, EH)  # strict <
    assert babel_accepts(w, EH)          # <=
    assert coherence_accepts([], 0.1) and babel_accepts([], 0.1)


def test_ald_delta_values():
    sig = np.array([1.0, 2.0])
    D = np.array([[0.0, 0.0], [1.0, 1.0], [-1.0, 2.0]])
    for x in D:
        assert abs(ald_delta(D, x, sig)) < 1e-12          # already in the dictionary
    assert ald_delta(D, [100.0, 100.0], sig) == pytest.approx(1.0, abs=1e-12)  # far away
    assert ald_delta(np.empty((0, 2)), [0.3, 0.1], sig) == 1.0
    # one-element dictionary: delta = 1 - k^2 with k = exp(-0.5 * (1/1 + 1/2))
    k = math.exp(-0.75)
    assert ald_delta(D[:1], [1.0, 1.0], sig) == pytest.approx(1.0 - k * k, abs=1e-14)
    # two-element dictionary: 1 - w^T K^-1 w with the 2x2 inverse written out
    D2 = np.array([[0.0], [1.0]])
    x = [0.4]
    w1, w2, k12 = math.exp(-0.08), math.exp(-0.18), EH
    det = 1.0 - k12 * k12
    quad = (w1 * w1 - 2 * k12 * w1 * w2 + w2 * w2) / det
    assert ald_delta(D2, x, [1.0]) == pytest.approx(1.0 - quad, abs=1e-13)

    # ALD rule inside an agent: delta = 1 - exp(-1) ~ 0.632
    for delta0, added in ((0.6, True), (0.65, False)):
        ag = OracleOklspi([1.0, 1.0], DiscreteActions([0.0, 1.0]), 0.9, 0.1, 10, "ald",
                          delta0, 1.0)
        ag.update([0.0], 0.0, 0.0, [0.0], True)
        ag.update([1.0], 0.0, 0.0, [0.0], True)  # x = [1, 0], distance 1 from [0, 0]
        assert ag.dictionary.shape[0] == (2 if added else 1)


def test_trust_region_and_extrapolation():
    w = np.array([0.2, 0.5, 0.5, 0.1])
    assert trust_region(w, 0.0).tolist() == []
    assert trust_region(w, 0.25).tolist() == [1]        # ceil(1.0) = 1; tie -> lower index
    assert trust_region(w, 0.3).tolist() == [1, 2]      # ceil(1.2) = 2
    assert trust_region(w, 0.5).tolist() == [1, 2]
    assert trust_region(w, 0.51).tolist() == [1, 2, 0]
    assert trust_region(w, 1.0).tolist() == [1, 2, 0, 3]
    assert len(trust_region(np.ones(25), 0.28)) == 7    # 0.28 * 25 = 7.000000000000001 in doubles

    # P = 2, n = 2: A diag blocks [1, 2] and [3, 4], b = [10, 20, 30, 40]
    A = np.diag([1.0, 2.0, 3.0, 4.0]) + 7.0 * (1 - np.eye(4))  # off-diagonals must be ignored
    b = np.array([10.0, 20.0, 30.0, 40.0])
    a_new, b_new = extrapolate_new_entries(A, b, [0.25, 0.75], 1.0, 2, 0.1)
    np.testing.assert_allclose(a_new, [0.25 * 1 + 0.75 * 3, 0.25 * 2 + 0.75 * 4], atol=1e-15)
    np.testing.assert_allclose(b_new, [0.25 * 10 + 0.75 * 30, 0.25 * 20 + 0.75 * 40], atol=1e-14)
    a_new, b_new = extrapolate_new_entries(A, b, [0.25, 0.75], 0.5, 2, 0.1)  # only element 1
    np.testing.assert_allclose(a_new, [3.0, 4.0]); np.testing.assert_allclose(b_new, [30.0, 40.0])
    a_new, b_new = extrapolate_new_entries(A, b, [0.25, 0.75], 0.0, 2, 0.1)
    np.testing.assert_array_equal(a_new, [0.1, 0.1]); np.testing.assert_array_equal(b_new, [0, 0])
    a_new, b_new = extrapolate_new_entries(A, b, [0.0, 0.0], 1.0, 2, 0.1)  # sum w not positive
    np.testing.assert_array_equal(a_new, [0.1, 0.1]); np.testing.assert_array_equal(b_new, [0, 0])


def test_underflowed_similarity_falls_back_to_beta():
    ag = OracleAolspi([1.0], ChebyshevActions(-1, 1, 1), 0.9, 0.25, 100, "coherence", 0.5, 1.0)
    ag.update([0.0], 1.0, 3.0, [0.0], True)
    ag.update([1000.0], 1.0, 3.0, [1000.0], True)  # w = exp(-5e5) = 0.0 -> beta, 0
    # element 2's diagonal block: beta + psi psi^T with psi = [1, 1], b = 0 + 3 * psi
    np.testing.assert_allclose(ag.A[2:, 2:], 0.25 * np.eye(2) + np.ones((2, 2)), atol=1e-15)
    np.testing.assert_allclose(ag.b[2:], [3.0, 3.0], atol=1e-15)


# ------------------------------------------------------------------------------------------
# (c) hand-computed multi-step runs
# ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("p_e", [0.0, 1.0])
def test_oklspi_hand_computed(p_e):
    """d = 1, U = {-1, +1}, Sigma = diag(1, 1) on [s; a], gamma = 0.5, beta = 0.1,
    coherence mu0 = 0.5, K_theta = 2."""
    beta, gamma = 0.1, 0.5
    ag = OracleOklspi([1.0, 1.0], DiscreteActions([-1.0, 1.0]), gamma, beta, 2,
                      "coherence", 0.5, p_e)

    # step 1: x1 = [0, -1] enters the empty dictionary with A_new = beta, b_new = 0.
    # u = [1]; theta = 0 -> pi(0) = first action -1 -> phi(0, -1) = [1]; v = 1 - 0.5 = 0.5
    assert ag.update([0.0], -1.0, 1.0, [0.0], False)
    np.testing.assert_allclose(ag.A, [[0.1 + 0.5]], atol=1e-15)
    np.testing.assert_allclose(ag.b, [1.0], atol=1e-15)
    assert ag.theta.tolist() == [0.0]

    # step 2: x2 = [0, 1], w = k(x1, x2) = exp(-2) < 0.5 -> added
    #   p_e = 1: A_new = 0.6, b_new = 1;  p_e = 0: A_new = beta, b_new = 0
    A_new, b_new = (0.6, 1.0) if p_e == 1.0 else (beta, 0.0)
    A_g = np.array([[0.6, 0.0], [0.0, A_new]])
    b_g = np.array([1.0, b_new])
    # u = k([0, 1]) = [e2, 1]; theta = 0 still -> pi(0) = -1 -> phi(0, -1) = [1, e2]
    u = np.array([E2, 1.0])
    v = np.array([E2 - 0.5, 1.0 - 0.5 * E2])
    A2 = A_g + np.array([[u[0] * v[0], u[0] * v[1]], [u[1] * v[0], u[1] * v[1]]])
    b2 = b_g + 2.0 * u
    assert ag.update([0.0], 1.0, 2.0, [0.0], False)
    assert ag.dictionary.tolist() == [[0.0, -1.0], [0.0, 1.0]]
    np.testing.assert_allclose(ag.A, A2, atol=1e-14)
    np.testing.assert_allclose(ag.b, b2, atol=1e-14)
    # second update -> solve, 2x2 by Cramer's rule
    det = A2[0, 0] * A2[1, 1] - A2[0, 1] * A2[1, 0]
    theta = np.array([(b2[0] * A2[1, 1] - A2[0, 1] * b2[1]) / det,
                      (A2[0, 0] * b2[1] - A2[1, 0] * b2[0]) / det])
    np.testing.assert_allclose(ag.theta, theta, atol=1e-12)

    # step 3: x = [0.1, -1]: w = [exp(-0.005), exp(-2.005)], max > 0.5 -> not added.
    # pi(0) under the new theta: Q(-1) = [1, e2].theta, Q(+1) = [e2, 1].theta
    q_m, q_p = theta[0] + E2 * theta[1], E2 * theta[0] + theta[1]
    phi_next = np.array([1.0, E2]) if q_m >= q_p else np.array([E2, 1.0])
    assert ag.greedy([0.0]) == (-1.0 if q_m >= q_p else 1.0)
    u3 = np.array([math.exp(-0.005), math.exp(-2.005)])
    v3 = u3 - 0.5 * phi_next
    assert not ag.update([0.1], -1.0, -1.0, [0.0], False)
    np.testing.assert_allclose(ag.A, A2 + np.outer(u3, v3), atol=1e-14)
    np.testing.assert_allclose(ag.b, b2 - u3, atol=1e-14)
    np.testing.assert_allclose(ag.theta, theta, atol=1e-12)  # 3rd update: no solve


@pytest.mark.parametrize("p_e", [0.0, 0.5, 1.0])
def test_aolspi_hand_computed(p_e):
    """d = 1, Chebyshev M = 1 on [-1, 1] (abar = a, psi = [1, a]), sigma = 1, gamma = 0.5,
    beta = 0.1, coherence mu0 = 0.7, no solve (K_theta = 100)."""
    beta = 0.1
    ag = OracleAolspi([1.0], ChebyshevActions(-1.0, 1.0, 1), 0.5, beta, 100,
                      "coherence", 0.7, p_e)

    # step 1: s = 0 enters; A = diag(beta, beta); u = [1, 0.5];
    # theta = 0 -> pi = middle = 0 -> psi = [1, 0] -> phi(0, 0) = [1, 0]; v = [0.5, 0.5]
    assert ag.update([0.0], 0.5, 1.0, [0.0], False)
    A1 = np.array([[0.1 + 0.5, 0.5], [0.25, 0.1 + 0.25]])  # [[0.6, 0.5], [0.25, 0.35]]
    b1 = np.array([1.0, 0.5])
    np.testing.assert_allclose(ag.A, A1, atol=1e-15)
    np.testing.assert_allclose(ag.b, b1, atol=1e-15)

    # step 2: s = 2, w = [e2] < 0.7 -> added. n = 1: ceil(p_e) = 1 element for p_e > 0.
    if p_e > 0:
        ad, bd = [0.6, 0.35], [1.0, 0.5]
    else:
        ad, bd = [beta, beta], [0.0, 0.0]
    A_g = np.zeros((4, 4)); A_g[:2, :2] = A1; A_g[2, 2], A_g[3, 3] = ad
    b_g = np.array([1.0, 0.5, bd[0], bd[1]])
    # phi_S(2) = [e2, 1], psi(-1) = [1, -1] -> u = [e2, -e2, 1, -1];
    # pi(2) = 0 (theta = 0) -> phi(2, 0) = [e2, 0, 1, 0]
    u = np.array([E2, -E2, 1.0, -1.0])
    v = u - 0.5 * np.array([E2, 0.0, 1.0, 0.0])
    A2 = A_g + np.outer(u, v)
    b2 = b_g - u
    assert ag.update([2.0], -1.0, -1.0, [2.0], False)
    np.testing.assert_allclose(ag.A, A2, atol=1e-14)
    np.testing.assert_allclose(ag.b, b2, atol=1e-14)
    assert ag.theta.tolist() == [0.0] * 4

    # step 3: s = 1, w = [eh, eh] (exact tie), max = 0.607 < 0.7 -> added. n = 2:
    #   p_e = 0.5 -> ceil(1) = 1 element, the tie goes to element 0
    #   p_e = 1   -> both, equal weights -> plain average of the two blocks' diagonals
    if p_e == 0.0:
        ad, bd = [beta, beta], [0.0, 0.0]
    elif p_e == 0.5:
        ad, bd = [A2[0, 0], A2[1, 1]], [b2[0], b2[1]]
    else:
        ad = [(A2[0, 0] + A2[2, 2]) / 2, (A2[1, 1] + A2[3, 3]) / 2]
        bd = [(b2[0] + b2[2]) / 2, (b2[1] + b2[3]) / 2]
    A_g = np.zeros((6, 6)); A_g[:4, :4] = A2; A_g[4, 4], A_g[5, 5] = ad
    b_g = np.concatenate([b2, bd])
    # terminal: v = u; phi_S(1) = [eh, eh, 1], psi(1) = [1, 1]
    u = np.array([EH, EH, EH, EH, 1.0, 1.0])
    assert ag.update([1.0], 1.0, 0.5, [3.0], True)
    assert ag.dictionary.tolist() == [[0.0], [2.0], [1.0]]
    np.testing.assert_allclose(ag.A, A_g + np.outer(u, u), atol=1e-14)
    np.testing.assert_allclose(ag.b, b_g + 0.5 * u, atol=1e-14)
    assert ag.theta.tolist() == [0.0] * 6


def test_aolspi_with_discrete_actions_hand_computed():
    """AOLSPI algebra with a one-hot basis: U = {-1, 1}, P = 2."""
    ag = OracleAolspi([1.0], DiscreteActions([-1.0, 1.0]), 0.5, 0.1, 1, "coherence", 0.5, 1.0)
    # s = 0, a = 1: u = [0, 1]; theta = 0 -> pi = -1 -> phi(0, -1) = [1, 0]; v = [-0.5, 1]
    ag.update([0.0], 1.0, 2.0, [0.0], False)
    A = np.array([[0.1, 0.0], [-0.5, 1.1]])
    np.testing.assert_allclose(ag.A, A, atol=1e-15)
    np.testing.assert_allclose(ag.b, [0.0, 2.0], atol=1e-15)
    # K_theta = 1: theta solved; A theta = b -> theta = [0, 2/1.1]
    np.testing.assert_allclose(ag.theta, [0.0, 2.0 / 1.1], atol=1e-14)
    assert ag.greedy([0.0]) == 1.0
    assert ag.q([0.0], 1.0) == pytest.approx(2.0 / 1.1, abs=1e-14)


# ------------------------------------------------------------------------------------------
# (e) section 3.4: once the dictionary is frozen, AOLSPI is OLSPI on that dictionary
# ------------------------------------------------------------------------------------------

def test_frozen_dictionary_aolspi_equals_olspi():
    rng = np.random.default_rng(7)
    sigma = np.array([0.2, 0.3])
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    acts = ChebyshevActions(-2.0, 2.0, 2)
    ao = OracleAolspi(sigma, acts, 0.9, 0.01, 5, "coherence", 0.6, 1.0)

    def transition(s):
        a = rng.uniform(-2.0, 2.0)
        s_next = np.clip(s + rng.normal(scale=0.1, size=2), lo, hi)
        return a, -float(s @ s), s_next

    # phase 1: random states in the box until the dictionary has stopped growing
    since_growth = 0
    s = rng.uniform(lo, hi)
    for _ in range(3000):
        a, r, s_next = transition(s)
        since_growth = 0 if ao.update(s, a, r, s_next, False) else since_growth + 1
        s = s_next if rng.random() > 0.05 else rng.uniform(lo, hi)
        if since_growth >= 200:
            break
    assert since_growth >= 200
    D = ao.dictionary.copy()
    assert 5 <= D.shape[0] < 100

    # OLSPI with the dictionary as its centres, in the same state
    ol = OracleOlspi(D, sigma, acts, 0.9, 0.01, 5)
    ol.A, ol.b, ol.theta = ao.A.copy(), ao.b.copy(), ao.theta.copy()
    ol.n_updates = ao.n_updates
    s = D[0].copy()
    np.testing.assert_allclose(ol.features(s, 0.3), ao.features(s, 0.3), rtol=0, atol=0)

    # phase 2: states near dictionary points (so no growth), identical A increments
    for t in range(60):
        s = D[rng.integers(D.shape[0])] + rng.normal(scale=0.02, size=2)
        a, r, s_next = rng.uniform(-2.0, 2.0), rng.normal(), D[rng.integers(D.shape[0])]
        terminal = bool(t % 11 == 10)
        A_ao, A_ol = ao.A.copy(), ol.A.copy()
        assert ao.update(s, a, r, s_next, terminal) is False
        ol.update(s, a, r, s_next, terminal)
        np.testing.assert_allclose(ao.A - A_ao, ol.A - A_ol, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ao.b, ol.b, rtol=0, atol=1e-10)
        np.testing.assert_allclose(ao.theta, ol.theta, rtol=1e-9, atol=1e-9)
        assert ao.greedy(s_next) == pytest.approx(ol.greedy(s_next), abs=1e-9)
    np.testing.assert_array_equal(ao.dictionary, D)


def test_frozen_dictionary_oklspi_increment_matches_fixed_kernel_basis():
    """Same argument for OKLSPI: once D is frozen, the TD increment is (14) with the fixed
    kernel vector k(s, a) over D, written out here directly."""
    rng = np.random.default_rng(11)
    sigma = np.array([0.3, 1.0])
    acts = DiscreteActions([-1.0, 0.0, 1.0])
    ok = OracleOklspi(sigma, acts, 0.8, 0.05, 3, "coherence", 0.5, 0.5)
    for _ in range(400):
        s = rng.uniform(-1, 1, 1)
        ok.update(s, acts.values[rng.integers(3)], rng.normal(), rng.uniform(-1, 1, 1), False)
    D = ok.dictionary.copy()
    for _ in range(30):
        j = rng.integers(D.shape[0])
        s, a = D[j, :1] + rng.normal(scale=0.01, size=1), D[j, 1]
        s_next = rng.uniform(-1, 1, 1)
        k = lambda ss, aa: np.exp(-0.5 * np.sum((D - np.r_[ss, aa]) ** 2 / sigma, axis=1))
        q_next = [k(s_next, u) @ ok.theta for u in acts.values]
        a_next = acts.values[int(np.argmax(q_next))]
        u = k(s, a)
        dA = np.outer(u, u - 0.8 * k(s_next, a_next))
        A_before = ok.A.copy()
        assert ok.update(s, a, 1.0, s_next, False) is False
        np.testing.assert_allclose(ok.A - A_before, dA, rtol=0, atol=1e-12)
