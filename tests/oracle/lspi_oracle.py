"""Independent NumPy reference ("oracle") for OLSPI, AOLSPI and OKLSPI.

Written from the paper "Least-squares policy iteration algorithms for robotics: Online,
continuous, and automatic" (equation numbers in brackets below) and from docs/conventions.md,
which fixes every choice the paper leaves open. Nothing here is derived from the C++ core.

Clarity over speed: every step is written the plain way (Gram matrices rebuilt from scratch,
explicit outer products, explicit loops where they read better).

Layout reminder (conventions page, "Feature layout: state-major"):
    phi(s, a)[i * P + j] = phi_S(s)[i] * psi(a)[j]
with N state basis functions phi_S and P action basis functions psi. Growing the state basis by
one function therefore appends P rows/columns at the end of A and P entries at the end of b.
"""

import math

import numpy as np
from numpy.polynomial import chebyshev as npcheb

__all__ = [
    "gaussian_kernel",
    "wendland_phi",
    "wendland_kernel",
    "tapered_kernel",
    "kernel_function",
    "chebyshev_values",
    "chebyshev_greedy",
    "rbf_grid",
    "exploration_epsilon",
    "coherence_accepts",
    "babel_accepts",
    "ald_delta",
    "ald_accepts",
    "trust_region",
    "extrapolate_new_entries",
    "ChebyshevActions",
    "DiscreteActions",
    "VectorChebyshevActions",
    "OracleOlspi",
    "OracleAolspi",
    "OracleOklspi",
]

# A root of dQ/dabar counts as real when |imag| <= REAL_ROOT_TOL * max(1, |real|).
REAL_ROOT_TOL = 1e-10


# --------------------------------------------------------------------------------------------
# Kernel (34) and grids
# --------------------------------------------------------------------------------------------

def gaussian_kernel(X, y, sigma):
    """Gaussian kernel (34) with Sigma = diag(sigma) between every row of X and the point y.

    k(x, y) = exp(-0.5 * sum_d (x_d - y_d)^2 / sigma_d)   (sigma are variances, not std devs),
    0 where it is below exp(-708) (docs/conventions.md).

    X: (n, d) points, y: (d,), sigma: (d,). Returns (n,). n = 0 gives an empty vector.
    """
    sigma = np.asarray(sigma, dtype=float).reshape(-1)
    X = np.asarray(X, dtype=float).reshape(-1, sigma.size)
    y = np.asarray(y, dtype=float).reshape(sigma.size)
    diff = X - y
    k = np.exp(-0.5 * np.sum(diff * diff / sigma, axis=1))
    return np.where(k < 3.307553003638408e-308, 0.0, k)  # flushed below exp(-708) (conventions)


def wendland_phi(r, d):
    """Wendland's C^2 function phi_{l,1}(r) = (1 - r)_+^(l+1) ((l+1) r + 1), l = floor(d/2) + 2
    (Wendland 2005, Thm 9.13: positive definite on R^d). Written from the formula, not the C++."""
    l = d // 2 + 2
    r = np.asarray(r, dtype=float)
    return np.where(r < 1.0, np.power(np.maximum(1.0 - r, 0.0), l + 1) * ((l + 1) * r + 1.0), 0.0)


def scaled_distance(X, y, sigma):
    """q(x, y) = sqrt(sum_d (x_d - y_d)^2 / sigma_d) between every row of X and y."""
    sigma = np.asarray(sigma, dtype=float).reshape(-1)
    X = np.asarray(X, dtype=float).reshape(-1, sigma.size)
    y = np.asarray(y, dtype=float).reshape(sigma.size)
    diff = X - y
    return np.sqrt(np.sum(diff * diff / sigma, axis=1))


def wendland_kernel(X, y, sigma, radius):
    """Compact kernel: phi_{l,1}(q(x, y) / radius), d = len(sigma); 0 for q >= radius."""
    return wendland_phi(scaled_distance(X, y, sigma) / radius, np.asarray(sigma).size)


def tapered_kernel(X, y, sigma, radius):
    """The Gaussian (34) times the Wendland taper of the same radius: exp(-q^2/2) phi(q / radius)."""
    return gaussian_kernel(X, y, sigma) * wendland_kernel(X, y, sigma, radius)


def kernel_function(kind="gaussian", radius=3.0):
    """The kernel of an agent's `kernel` option, as f(X, y, sigma)."""
    if kind == "gaussian":
        return gaussian_kernel
    if kind == "wendland":
        return lambda X, y, sigma: wendland_kernel(X, y, sigma, radius)
    if kind == "tapered":
        return lambda X, y, sigma: tapered_kernel(X, y, sigma, radius)
    raise ValueError(f"kernel must be gaussian, wendland or tapered, got {kind!r}")


def rbf_grid(lo, hi, n_per_dim):
    """OLSPI RBF centres: linspace(lo_d, hi_d, n_d) per dimension (endpoints included),
    combined C-style (last dimension fastest). Returns (prod(n_d), d)."""
    lo = np.atleast_1d(np.asarray(lo, dtype=float))
    hi = np.atleast_1d(np.asarray(hi, dtype=float))
    n = np.broadcast_to(np.atleast_1d(np.asarray(n_per_dim, dtype=int)), lo.shape)
    axes = [np.linspace(lo[k], hi[k], int(n[k])) for k in range(lo.size)]
    mesh = np.meshgrid(*axes, indexing="ij")  # 'ij' + C-order ravel -> last dimension fastest
    return np.stack([m.ravel() for m in mesh], axis=1)


def exploration_epsilon(t, epsilon, epsilon_min, horizon):
    """Exploration schedule (33): epsilon_t = max(epsilon * (1 - t / (0.75 * horizon)), epsilon_min).

    `t` counts steps (of the trial, or of the whole run with the total-time schedule) and `horizon`
    is the matching length in steps (the paper's t_S * t / t_max with t_max / t_S = horizon)."""
    return max(epsilon * (1.0 - t / (0.75 * horizon)), epsilon_min)


# --------------------------------------------------------------------------------------------
# Chebyshev action basis (6), (7)
# --------------------------------------------------------------------------------------------

def chebyshev_values(abar, M):
    """T_0(abar), ..., T_M(abar): Chebyshev polynomials of the first kind (6), by the three-term
    recurrence T_0 = 1, T_1 = x, T_{j+1} = 2 x T_j - T_{j-1}. Returns (M+1,)."""
    x = float(abar)
    T = np.empty(M + 1)
    T[0] = 1.0
    if M >= 1:
        T[1] = x
    for j in range(1, M):
        T[j + 1] = 2.0 * x * T[j] - T[j - 1]
    return T


def _chebyshev_q(c, abar):
    """Q(s, abar) = sum_j c_j T_j(abar) (7), literally as the conventions page writes it."""
    c = np.asarray(c, dtype=float)
    return float(np.dot(c, chebyshev_values(abar, c.size - 1)))


def chebyshev_greedy(c):
    """argmax over abar in [-1, 1] of sum_j c_j T_j(abar)  (policy improvement (1) via (7)).

    Conventions page: if c_1 = ... = c_M = 0 exactly, Q does not depend on the action and the
    answer is abar = 0. Otherwise the candidates are, in this order, -1, the real roots of dQ/dabar
    strictly inside (-1, 1) in ascending order, and +1; the first candidate with the largest Q wins.
    """
    c = np.asarray(c, dtype=float).reshape(-1)
    if c.size <= 1 or np.all(c[1:] == 0.0):
        return 0.0
    # Stationary points: roots of the derivative, itself a Chebyshev series.
    roots = np.atleast_1d(npcheb.chebroots(npcheb.chebder(c)))
    interior = []
    for root in roots:
        re, im = float(np.real(root)), float(np.imag(root))
        if abs(im) <= REAL_ROOT_TOL * max(1.0, abs(re)) and -1.0 < re < 1.0:
            interior.append(re)
    candidates = [-1.0] + sorted(interior) + [1.0]
    best_abar, best_q = candidates[0], _chebyshev_q(c, candidates[0])
    for abar in candidates[1:]:
        q = _chebyshev_q(c, abar)
        if q > best_q:  # strict: the first maximum wins
            best_abar, best_q = abar, q
    return float(best_abar)


class ChebyshevActions:
    """Scalar continuous action on [lo, hi] with Chebyshev basis of degree M (6): P = M + 1,
    psi_j(a) = T_j(abar), abar = 2 (a - lo) / (hi - lo) - 1."""

    def __init__(self, lo, hi, M):
        self.lo = float(lo)
        self.hi = float(hi)
        self.M = int(M)
        if not self.hi > self.lo:
            raise ValueError("need hi > lo")
        if self.M < 0:
            raise ValueError("need M >= 0")

    @property
    def size(self):
        return self.M + 1

    def scale(self, a):
        """a in [lo, hi] -> abar in [-1, 1] (no clipping)."""
        return 2.0 * (float(a) - self.lo) / (self.hi - self.lo) - 1.0

    def unscale(self, abar):
        """abar in [-1, 1] -> a = lo + (abar + 1) (hi - lo) / 2 (conventions page)."""
        return self.lo + (float(abar) + 1.0) * (self.hi - self.lo) / 2.0

    def basis(self, a):
        return chebyshev_values(self.scale(a), self.M)

    def greedy(self, coeffs):
        """coeffs (P,) are the c_j of (7) for the current state; returns the greedy action a,
        clamped to [lo, hi] (the conventions page: the formula can round one ulp past hi)."""
        return min(max(self.unscale(chebyshev_greedy(coeffs)), self.lo), self.hi)


class DiscreteActions:
    """Discrete action set U = (u_0, ..., u_{P-1}) with one-hot basis psi_j(a) = [a == u_j]."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=float).reshape(-1)
        if self.values.size == 0:
            raise ValueError("empty action set")

    @property
    def size(self):
        return self.values.size

    def index(self, a):
        """Index of the first set value equal to a (exact equality)."""
        hits = np.flatnonzero(self.values == float(a))
        if hits.size == 0:
            raise ValueError(f"action {a!r} is not one of the set's values {self.values.tolist()}")
        return int(hits[0])

    def scale(self, a):
        """Not meaningful for a discrete set; kept for interface symmetry (identity)."""
        return float(a)

    def basis(self, a):
        self.index(a)  # validates that a is exactly one of the values
        return (self.values == float(a)).astype(float)

    def greedy(self, coeffs):
        """coeffs (P,) are Q(s, u_j); argmax over the set in its order, ties to the first."""
        q = np.asarray(coeffs, dtype=float).reshape(-1)
        return float(self.values[int(np.argmax(q))])  # np.argmax returns the first maximum


class VectorChebyshevActions:
    """Vector actions in the box [lo, hi] (d_a = len(lo)) with a Chebyshev basis (issue 14):
    abar_i = 2 (a_i - lo_i) / (hi_i - lo_i) - 1, psi_t(a) = prod_i T_{k_ti}(abar_i) over the terms
    k_t: all degree tuples with every k_i <= M ("tensor") or sum k_i <= M ("total_degree"), in
    lexicographic order with the first variable slowest (docs/conventions.md).

    greedy() is written for the bases whose maximum has a closed form here: total degree <= 2 (a
    quadratic: the best of the stationary points of every face of the box) and tensor degree 1
    (multilinear: the best vertex)."""

    def __init__(self, lo, hi, M, basis):
        import itertools

        self.lo = np.asarray(lo, dtype=float).reshape(-1)
        self.hi = np.asarray(hi, dtype=float).reshape(-1)
        self.M = int(M)
        self.kind = basis
        d = self.lo.size
        self.terms = [k for k in itertools.product(range(self.M + 1), repeat=d)
                      if basis == "tensor" or sum(k) <= self.M]

    @property
    def size(self):
        return len(self.terms)

    def scale(self, a):
        return 2.0 * (np.asarray(a, dtype=float) - self.lo) / (self.hi - self.lo) - 1.0

    def unscale(self, abar):
        return np.clip(self.lo + (np.asarray(abar, dtype=float) + 1.0) * (self.hi - self.lo) / 2.0, self.lo, self.hi)

    def basis_scaled(self, abar):
        T = [chebyshev_values(x, self.M) for x in abar]
        return np.array([np.prod([T[i][k[i]] for i in range(len(k))]) for k in self.terms])

    def basis(self, a):
        return self.basis_scaled(self.scale(a))

    def greedy(self, coeffs):
        """The maximiser of sum_t c_t psi_t over the box (see the class comment)."""
        import itertools

        c = np.asarray(coeffs, dtype=float)
        d = self.lo.size
        value = lambda x: float(c @ self.basis_scaled(x))  # noqa: E731
        candidates = [np.array(v, dtype=float) for v in itertools.product((-1.0, 1.0), repeat=d)]
        if self.kind == "total_degree" and self.M == 2:
            # Power form q(x) = q0 + g.x + x^T H x / 2 (T_1 = x, T_2 = 2 x^2 - 1): read off by
            # finite differences of the series itself, exact for a quadratic up to rounding.
            e = np.eye(d)
            g = np.array([(value(e[i]) - value(-e[i])) / 2.0 for i in range(d)])
            H = np.empty((d, d))
            for i in range(d):
                for j in range(d):
                    H[i, j] = (value(e[i] + e[j]) - value(e[i] - e[j]) - value(-e[i] + e[j]) + value(-e[i] - e[j])) / 4.0
            for fixed in itertools.product((None, -1.0, 1.0), repeat=d):
                free = [i for i in range(d) if fixed[i] is None]
                x = np.array([0.0 if f is None else f for f in fixed])
                if free:
                    Hff = H[np.ix_(free, free)]
                    if abs(np.linalg.det(Hff)) < 1e-300:
                        continue
                    rhs = -(g[free] + H[np.ix_(free, [i for i in range(d) if i not in free])] @ x[[i for i in range(d) if i not in free]])
                    xf = np.linalg.solve(Hff, rhs)
                    if not np.all((xf > -1.0) & (xf < 1.0)):
                        continue
                    x[free] = xf
                candidates.append(x)
        elif self.M > 1:  # degree <= 1 in each variable: multilinear, a vertex is a maximiser
            raise NotImplementedError("the oracle's greedy covers total degree <= 2 and tensor degree <= 1")
        best = max(candidates, key=value)
        return self.unscale(best)


# --------------------------------------------------------------------------------------------
# Sparsification rules (10)-(13), (18), Remark 1, and extrapolation (29)-(32)
# --------------------------------------------------------------------------------------------

def coherence_accepts(w, mu0):
    """Coherence criterion (18) for a unit-norm kernel: add if max_l |w_l| < mu0 (strict).
    An empty dictionary always accepts."""
    w = np.asarray(w, dtype=float)
    return w.size == 0 or bool(np.max(np.abs(w)) < mu0)


def babel_accepts(w, mu0):
    """Babel criterion (Remark 1): add if sum_l |w_l| <= mu0. An empty dictionary accepts."""
    w = np.asarray(w, dtype=float)
    return w.size == 0 or bool(np.sum(np.abs(w)) <= mu0)


def gram_matrix(D, sigma, kernel=gaussian_kernel):
    """K_ij = k(x_i, x_j) over the dictionary (11), built from scratch."""
    D = np.asarray(D, dtype=float)
    n = D.shape[0]
    K = np.empty((n, n))
    for j in range(n):
        K[:, j] = kernel(D, D[j], sigma)
    return K


def ald_delta(D, x, sigma, kernel=gaussian_kernel):
    """ALD approximation error (10): delta = K_** - K_*^T K^{-1} K_*, with (11)-(13).

    Deliberately non-recursive: K is rebuilt and solved (np.linalg.solve) on every call.
    An empty dictionary gives delta = K_** (= 1 for the Gaussian kernel)."""
    D = np.asarray(D, dtype=float).reshape(-1, np.asarray(sigma).size)
    x = np.asarray(x, dtype=float).reshape(-1)
    k_ss = float(kernel(x[None, :], x, sigma)[0])  # (13)
    if D.shape[0] == 0:
        return k_ss
    K = gram_matrix(D, sigma, kernel)  # (11)
    k_s = kernel(D, x, sigma)  # (12)
    return k_ss - float(k_s @ np.linalg.solve(K, k_s))  # (10)


def ald_accepts(D, x, sigma, delta0, kernel=gaussian_kernel):
    """ALD: add if delta > delta0 (strict). An empty dictionary always accepts."""
    D = np.asarray(D, dtype=float)
    return D.shape[0] == 0 or ald_delta(D, x, sigma, kernel) > delta0


def trust_region(w, p_e):
    """Trust radius set D~ (30): indices of the ceil(p_e * n) largest w_l, n = len(w).

    Ties keep the lower index first (stable sort on -w). p_e = 0 gives the empty set.
    Returned in ranking order (largest first); the sums in (30)-(32) do not depend on it
    up to rounding, and the oracle sums in this order."""
    w = np.asarray(w, dtype=float)
    n = w.size
    # ceil(p_e * n), forgiving the rounding of the product (0.28 * 25 = 7.000000000000001 -> 7)
    m = min(n, int(math.ceil(p_e * n - 1e-9)))
    order = np.argsort(-w, kind="stable")
    return order[:m]


def extrapolate_new_entries(A, b, w, p_e, P, beta):
    """New diagonal entries of A and new entries of b for one added dictionary element.

    (29)-(30) for OKLSPI (P = 1) and (31)-(32) for AOLSPI, per action term j (block-diagonal
    only, per the conventions page):
        A_new[j, j] = sum_{l in D~} w_l A[lP+j, lP+j] / sum_{l in D~} w_l
        b_new[j]    = sum_{l in D~} w_l b[lP+j]        / sum_{l in D~} w_l
    If D~ is empty or sum_{l in D~} w_l is not positive: A_new[j, j] = beta, b_new[j] = 0.
    Returns (a_diag (P,), b_new (P,)).
    """
    w = np.asarray(w, dtype=float)
    idx = trust_region(w, p_e)
    a_diag = np.full(P, float(beta))
    b_new = np.zeros(P)
    if idx.size == 0:
        return a_diag, b_new
    wsum = 0.0
    for l in idx:
        wsum += w[l]
    if not wsum > 0.0:
        return a_diag, b_new
    for j in range(P):
        num_a = 0.0
        num_b = 0.0
        for l in idx:
            num_a += w[l] * A[l * P + j, l * P + j]
            num_b += w[l] * b[l * P + j]
        a_diag[j] = num_a / wsum
        b_new[j] = num_b / wsum
    return a_diag, b_new


# --------------------------------------------------------------------------------------------
# Agents
# --------------------------------------------------------------------------------------------

class _OracleLspiBase:
    """What all three agents share: the TD update (4)-(5) / (14)-(15) and the policy improvement
    every K_theta-th update. Subclasses supply `features(s, a)` and `greedy(s)`."""

    def __init__(self, actions, gamma, beta, k_theta):
        self.actions = actions
        self.gamma = float(gamma)
        self.beta = float(beta)
        self.k_theta = int(k_theta)
        if self.k_theta < 1:
            raise ValueError("k_theta must be >= 1")
        self.n_updates = 0  # TD updates over the agent's whole life

    # -- interface --------------------------------------------------------------------------
    def features(self, s, a):
        raise NotImplementedError

    def greedy(self, s):
        raise NotImplementedError

    def q(self, s, a):
        """Q(s, a) = phi(s, a)^T theta (3)."""
        return float(self.features(s, a) @ self.theta)

    def update(self, s, a, r, s_next, terminal):
        """One online step (Tables 2 and 3, order fixed by the conventions page):
        1-2. sparsification and growth (kernel agents only), 3. TD update, 4. policy improvement.
        Returns True if the dictionary grew."""
        grew = self._maybe_grow(s, a)
        self._td_update(s, a, r, s_next, terminal)
        self._policy_improvement()
        return grew

    # -- shared steps -----------------------------------------------------------------------
    def _maybe_grow(self, s, a):
        return False  # fixed basis

    def _td_update(self, s, a, r, s_next, terminal):
        """(4)-(5), (14)-(15): A += u v^T, b += u r with u = phi(s, a) and
        v = u - gamma phi(s', pi(s')), pi greedy under the current theta; v = u if terminal."""
        u = self.features(s, a)
        if terminal:
            v = u.copy()
        else:
            a_next = self.greedy(s_next)
            v = u - self.gamma * self.features(s_next, a_next)
        self.A = self.A + np.outer(u, v)
        self.b = self.b + u * float(r)

    def _policy_improvement(self):
        """theta = A^{-1} b after every K_theta-th TD update (Tables 2, 3 lines 15-19);
        np.linalg.solve is LAPACK gesv, i.e. dense LU with partial pivoting."""
        self.n_updates += 1
        if self.n_updates % self.k_theta == 0:
            if self.beta == 0.0 and self.A.size:
                # The A = 0 start: a still singular A keeps theta (conventions, A_start "zero"):
                # a pivot of LAPACK's LU (getrf, partial pivoting) at most 1e-10 times the largest.
                import scipy.linalg

                pivots = np.abs(np.diag(scipy.linalg.lu_factor(self.A)[0]))
                if not pivots.min() > 1e-10 * pivots.max():
                    return
            self.theta = np.linalg.solve(self.A, self.b)


class _StateTimesActionBasis:
    """Mixin for agents with phi(s, a) = phi_S(s) (x) psi(a) (state-major (6)/(24)).
    Subclasses supply `state_features(s)` (N,)."""

    def features(self, s, a):
        return np.kron(self.state_features(s), self.actions.basis(a))

    def action_coefficients(self, s):
        """c_j = sum_i phi_S(s)[i] theta[i P + j] (7); for a discrete set these are Q(s, u_j)."""
        P = self.actions.size
        phi_s = self.state_features(s)
        return phi_s @ self.theta.reshape(phi_s.size, P)

    def greedy(self, s):
        """pi(s) (1): Chebyshev -> maximiser of (7); discrete -> argmax, first wins."""
        return self.actions.greedy(self.action_coefficients(s))


class OracleOlspi(_StateTimesActionBasis, _OracleLspiBase):
    """OLSPI with a fixed Gaussian-RBF state basis (34) at `centers` (N, d)."""

    def __init__(self, centers, sigma, actions, gamma, beta, k_theta):
        super().__init__(actions, gamma, beta, k_theta)
        self.sigma = np.asarray(sigma, dtype=float).reshape(-1)
        self.centers = np.asarray(centers, dtype=float).reshape(-1, self.sigma.size)
        n_phi = self.centers.shape[0] * actions.size
        self.A = self.beta * np.eye(n_phi)  # A = beta I
        self.b = np.zeros(n_phi)
        self.theta = np.zeros(n_phi)

    def state_features(self, s):
        return gaussian_kernel(self.centers, s, self.sigma)


class _KernelDictionaryBase(_OracleLspiBase):
    """Dictionary sparsification and online expansion shared by AOLSPI and OKLSPI.

    `block` is the number of feature entries per dictionary element (P for AOLSPI, 1 for OKLSPI).
    Subclasses supply `dictionary_point(s, a)` (the x the dictionary is built on)."""

    RULES = ("coherence", "ald", "babel")

    def __init__(self, sigma, actions, gamma, beta, k_theta, rule, threshold, p_e, block,
                 kernel="gaussian", radius=3.0):
        super().__init__(actions, gamma, beta, k_theta)
        self.kernel = kernel_function(kernel, radius)
        if rule not in self.RULES:
            raise ValueError(f"rule must be one of {self.RULES}, got {rule!r}")
        self.sigma = np.asarray(sigma, dtype=float).reshape(-1)
        self.rule = rule
        self.threshold = float(threshold)
        self.p_e = float(p_e)
        self.block = int(block)
        self.dictionary = np.empty((0, self.sigma.size))  # insertion order
        self.A = np.zeros((0, 0))
        self.b = np.zeros(0)
        self.theta = np.zeros(0)

    def kernel_vector(self, x):
        """k(x) = [k(x_1, x), ..., k(x_n, x)] over the dictionary (8), (23)."""
        return self.kernel(self.dictionary, x, self.sigma)

    def accepts(self, x):
        """Step 1 of the conventions page: does x enter the dictionary?"""
        if self.dictionary.shape[0] == 0:
            return True
        if self.rule == "coherence":  # (18)
            return coherence_accepts(self.kernel_vector(x), self.threshold)
        if self.rule == "babel":  # Remark 1
            return babel_accepts(self.kernel_vector(x), self.threshold)
        return ald_accepts(self.dictionary, x, self.sigma, self.threshold, self.kernel)  # (10)-(13)

    def _maybe_grow(self, s, a):
        x = self.dictionary_point(s, a)
        if not self.accepts(x):
            return False
        self._grow(x)
        return True

    def _grow(self, x):
        """Step 2: (20) for OKLSPI, (25)-(28) for AOLSPI in the state-major layout: P new rows
        and columns at the end of A (zero except the diagonal, from (29)-(32)), P new entries at
        the end of b, P zero entries at the end of theta; then x is appended to D."""
        w = self.kernel_vector(x)  # similarity to the n elements before the addition
        a_diag, b_new = extrapolate_new_entries(self.A, self.b, w, self.p_e, self.block, self.beta)
        n_old = self.A.shape[0]
        n_new = n_old + self.block
        A = np.zeros((n_new, n_new))
        A[:n_old, :n_old] = self.A  # blkdiag(A, A_new) (20)
        A[n_old:, n_old:] = np.diag(a_diag)
        self.A = A
        self.b = np.concatenate([self.b, b_new])
        self.theta = np.concatenate([self.theta, np.zeros(self.block)])
        self.dictionary = np.vstack([self.dictionary, x[None, :]])


class OracleAolspi(_StateTimesActionBasis, _KernelDictionaryBase):
    """AOLSPI (Table 3): state dictionary D_S, phi_S(s) = k_S(s) (23), features (24)."""

    def __init__(self, sigma, actions, gamma, beta, k_theta, rule, threshold, p_e, kernel="gaussian", radius=3.0):
        super().__init__(sigma, actions, gamma, beta, k_theta, rule, threshold, p_e,
                         block=actions.size, kernel=kernel, radius=radius)

    def dictionary_point(self, s, a):
        return np.asarray(s, dtype=float).reshape(self.sigma.size)

    def state_features(self, s):
        return self.kernel_vector(np.asarray(s, dtype=float).reshape(self.sigma.size))


class OracleOklspi(_KernelDictionaryBase):
    """OKLSPI (Table 2): dictionary over the joint point x = [s; a] (raw action value),
    phi(s, a) = k(x) (8), P = 1 in the layout; `actions` must be a DiscreteActions."""

    def __init__(self, sigma, actions, gamma, beta, k_theta, rule, threshold, p_e, kernel="gaussian", radius=3.0):
        if not isinstance(actions, DiscreteActions):
            raise TypeError("OKLSPI needs a DiscreteActions set")
        super().__init__(sigma, actions, gamma, beta, k_theta, rule, threshold, p_e, block=1,
                         kernel=kernel, radius=radius)

    def dictionary_point(self, s, a):
        s = np.asarray(s, dtype=float).reshape(self.sigma.size - 1)
        return np.concatenate([s, [float(a)]])

    def features(self, s, a):
        return self.kernel_vector(self.dictionary_point(s, a))

    def action_values(self, s):
        """Q(s, u_j) = k([s; u_j])^T theta for every u_j in the set."""
        return np.array([self.q(s, u) for u in self.actions.values])

    def greedy(self, s):
        """pi(s) = argmax_u Q(s, u) (1), first maximum wins."""
        return self.actions.greedy(self.action_values(s))


class OracleContinuousOklspi(_KernelDictionaryBase):
    """Continuous-action OKLSPI (issue 14): OKLSPI's dictionary over x = [s; a] and features
    phi(s, a) = k(x) (8), with a scalar action in [low, high]. The greedy action is found here
    independently of the C++ method: the best point of a dense grid of Q(s, .) computed through
    the joint kernel, refined by bisection on the sign of
    dQ/da = sum_l theta_l k_l (a_l - a) / sigma_a (the derivative of (34) in its last coordinate)
    between the grid point's neighbours."""

    GRID = 1201

    def __init__(self, sigma, low, high, gamma, beta, k_theta, rule, threshold, p_e):
        super().__init__(sigma, None, gamma, beta, k_theta, rule, threshold, p_e, block=1)
        self.low, self.high = float(low), float(high)

    def dictionary_point(self, s, a):
        s = np.asarray(s, dtype=float).reshape(self.sigma.size - 1)
        return np.concatenate([s, [float(a)]])

    def features(self, s, a):
        return self.kernel_vector(self.dictionary_point(s, a))

    def slope(self, s, a):
        k = self.features(s, a)
        return float(np.sum(self.theta * k * (self.dictionary[:, -1] - a)) / self.sigma[-1])

    def greedy(self, s):
        grid = np.linspace(self.low, self.high, self.GRID)
        points = np.column_stack([np.tile(np.asarray(s, dtype=float), (grid.size, 1)), grid])
        diff = points[:, None, :] - self.dictionary[None, :, :]  # (grid, |D|, d): the joint kernel (34)
        k = np.exp(-0.5 * np.sum(diff * diff / self.sigma, axis=2))
        values = np.where(k < 3.307553003638408e-308, 0.0, k) @ self.theta  # Q on the grid (8)
        i = int(np.argmax(values))  # first maximum: the low end when Q is constant (theta = 0)
        best, best_value = float(grid[i]), float(values[i])
        left, right = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
        if self.slope(s, left) > 0.0 > self.slope(s, right):
            for _ in range(80):  # bisection on the sign of dQ/da: to the last bit of the bracket
                middle = 0.5 * (left + right)
                if middle in (left, right):
                    break
                if self.slope(s, middle) > 0.0:
                    left = middle
                else:
                    right = middle
            root = 0.5 * (left + right)
            if self.q(s, root) > best_value:
                best = float(root)
        return best
