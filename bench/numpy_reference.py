"""NumPy/SciPy reference for the lspi benchmark (issue #5): the same AOLSPI learning step as the
C++ core, written as well as NumPy allows, timed call by call the same way as lspi_bench.

Same problem as bench/lspi_bench.cpp: the DC-motor pendulum, a dictionary of |D| states on a
regular grid over [-pi, pi] x [-15 pi, 15 pi], the Gaussian kernel (34) with Sigma = diag(h_d^2)
(h_d the grid spacing), Chebyshev actions of degree M = 2 on [-3, 3], state-major features
phi[i*3 + j] = k_i(s) T_j(abar), gamma = 0.98, coherence mu0 = 0.5 (never admitting inside the
box), A = I at the start, policy improvement every K_theta = 5 steps.

How it is written (the fastest forms measured for these sizes):
- kernels with preallocated buffers (np.subtract / np.square / np.dot / np.exp with out=);
- the rank-one update A += u v^T in place with scipy.linalg.blas.dger(overwrite_a=1) on a
  Fortran-ordered A (np.outer would build an n x n temporary);
- "direct": LU every K_theta steps with scipy.linalg.lu_factor / lu_solve (lu_factor must copy A,
  which is kept);
- "sherman-morrison": A^{-1} kept; z = A^{-1} u and w = A^{-T} v with blas.dgemv into
  preallocated vectors, then blas.dger(-1/d) in place: three passes over the matrix, as NumPy
  cannot fuse them; the policy improvement is one dgemv;
- the closed-form argmax of the degree-2 Chebyshev polynomial in Python floats (the C++ core
  uses its general exact argmax; for M = 2 both give the same candidates and tie rule).

OPENBLAS_NUM_THREADS (and the OpenMP / MKL counterparts) are pinned to 1 before NumPy is imported.
Run on its own: ``python bench/numpy_reference.py [--sizes 40,121] [--quick] [--out FILE]``.
"""

from __future__ import annotations

import os
import sys

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
if "numpy" in sys.modules:  # pragma: no cover - only when imported late by someone else
    print("numpy_reference: numpy was imported before OPENBLAS_NUM_THREADS=1 was set; "
          "BLAS may use more than one thread", file=sys.stderr)

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from typing import Callable, Dict, List, Optional  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.linalg import blas, lu_factor, lu_solve  # noqa: E402

PI = math.pi
M = 2
P = M + 1
K_THETA = 5
GAMMA = 0.98
MU0 = 0.5
LO, HI = -3.0, 3.0
POOL = 4096
DEFAULT_SIZES = (40, 80, 121, 242, 484)


# ------------------------------------------------------------------------------- the problem

def pendulum_step(alpha: np.ndarray, omega: np.ndarray, u: np.ndarray):
    """One RK4 step (Ts = 0.005 s) of the DC-motor pendulum, vectorised; wraps and clips."""
    J, m, g, l, b, K, R, h = 1.91e-4, 0.055, 9.81, 0.042, 3e-6, 0.0536, 9.5, 0.005
    u = np.clip(u, -3.0, 3.0)

    def accel(a, w):
        return (m * g * l * np.sin(a) - b * w - K * K / R * w + K / R * u) / J

    k1a, k1w = omega, accel(alpha, omega)
    k2a, k2w = omega + 0.5 * h * k1w, accel(alpha + 0.5 * h * k1a, omega + 0.5 * h * k1w)
    k3a, k3w = omega + 0.5 * h * k2w, accel(alpha + 0.5 * h * k2a, omega + 0.5 * h * k2w)
    k4a, k4w = omega + h * k3w, accel(alpha + h * k3a, omega + h * k3w)
    alpha = alpha + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
    omega = omega + h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
    alpha = np.mod(alpha + PI, 2 * PI) - PI
    omega = np.clip(omega, -15 * PI, 15 * PI)
    return alpha, omega


def grid_shape(entries: int):
    na = 1
    f = 1
    while f * f <= entries:
        if entries % f == 0:
            na = f
        f += 1
    return na, entries // na


def make_problem(entries: int, seed: int) -> Dict[str, np.ndarray]:
    """Dictionary grid (|D|, 2), sigma (2,), theta0 (n,), and a pool of pendulum transitions."""
    na, nw = grid_shape(entries)
    lo, hi = np.array([-PI, -15 * PI]), np.array([PI, 15 * PI])
    axes = [np.linspace(lo[0], hi[0], na), np.linspace(lo[1], hi[1], nw)]
    grid = np.array([[a, w] for a in axes[0] for w in axes[1]])
    counts = (na, nw)
    spacing = np.array([(hi[d] - lo[d]) if counts[d] == 1 else (hi[d] - lo[d]) / (counts[d] - 1)
                        for d in range(2)])
    sigma = spacing ** 2
    rng = np.random.default_rng(seed)
    s = np.column_stack([rng.uniform(-PI, PI, POOL), rng.uniform(-15 * PI, 15 * PI, POOL)])
    a = rng.uniform(-3.0, 3.0, POOL)
    r = -5.0 * s[:, 0] ** 2 - 0.1 * s[:, 1] ** 2 - a ** 2
    a2, w2 = pendulum_step(s[:, 0], s[:, 1], a)
    s2 = np.column_stack([a2, w2])
    theta0 = rng.uniform(-1.0, 1.0, P * entries)
    return {"grid": grid, "sigma": sigma, "theta0": theta0, "s": s, "a": a, "r": r, "s2": s2,
            "shape": np.array([na, nw])}


def cheb2_argmax(c0: float, c1: float, c2: float) -> float:
    """argmax over abar in [-1, 1] of c0 + c1 abar + c2 (2 abar^2 - 1); candidates -1, the
    interior stationary point, +1, the first largest wins; a constant polynomial gives 0."""
    if c1 == 0.0 and c2 == 0.0:
        return 0.0
    best, best_value = -1.0, c0 - c1 + c2
    if c2 != 0.0:
        x = -c1 / (4.0 * c2)
        if -1.0 < x < 1.0:
            value = c0 + c1 * x + c2 * (2.0 * x * x - 1.0)
            if value > best_value:
                best, best_value = x, value
    if c0 + c1 + c2 > best_value:
        best = 1.0
    return best


class ReferenceAolspi:
    """The AOLSPI per-step path in NumPy, with every buffer preallocated."""

    def __init__(self, grid: np.ndarray, sigma: np.ndarray, theta0: np.ndarray, solver: str):
        self.grid = np.ascontiguousarray(grid, dtype=np.float64)  # (|D|, 2)
        self.entries = self.grid.shape[0]
        self.n = P * self.entries
        self.neg_half_inv_sigma = -0.5 / np.asarray(sigma, dtype=np.float64)
        self.solver = solver
        n, E = self.n, self.entries
        self.diff = np.empty((E, 2))
        self.k = np.empty(E)
        self.k2 = np.empty(E)
        self.u = np.empty(n)
        self.phi2 = np.empty(n)
        self.v = np.empty(n)
        self.z = np.empty(n)
        self.w = np.empty(n)
        self.c = np.empty(P)
        self.psi = np.empty(P)
        self.matrix = np.asfortranarray(np.eye(n))  # A (direct) or A^{-1} (Sherman-Morrison)
        self.b = np.zeros(n)
        self.theta = np.array(theta0, dtype=np.float64)
        self.theta_blocks = self.theta.reshape(E, P)  # view: row i = entry i's P action terms
        self.steps = 0
        self.failed = 0

    # kernel vector k_S(s) (23) with the Gaussian kernel (34)
    def kernel(self, s: np.ndarray, out: np.ndarray) -> np.ndarray:
        np.subtract(self.grid, s, out=self.diff)
        np.square(self.diff, out=self.diff)
        np.dot(self.diff, self.neg_half_inv_sigma, out=out)
        np.exp(out, out=out)
        return out

    def _basis(self, a: float) -> np.ndarray:
        abar = 2.0 * (a - LO) / (HI - LO) - 1.0
        psi = self.psi
        psi[0], psi[1], psi[2] = 1.0, abar, 2.0 * abar * abar - 1.0
        return psi

    # phi(s, a) from a kernel vector already computed
    def product(self, k: np.ndarray, a: float, out: np.ndarray) -> np.ndarray:
        np.multiply(k[:, None], self._basis(a), out=out.reshape(self.entries, P))
        return out

    def features(self, s: np.ndarray, a: float, out: np.ndarray) -> np.ndarray:
        return self.product(self.kernel(s, self.k), a, out)

    def greedy_from_kernel(self, k: np.ndarray) -> float:
        np.dot(k, self.theta_blocks, out=self.c)
        c0, c1, c2 = self.c.tolist()
        abar = cheb2_argmax(c0, c1, c2)
        return LO + 0.5 * (abar + 1.0) * (HI - LO)

    def greedy(self, s: np.ndarray) -> float:
        return self.greedy_from_kernel(self.kernel(s, self.k2))

    # the rank-one update of the stored matrix (and b)
    def rank_one(self, u: np.ndarray, v: np.ndarray, r: float) -> None:
        if self.solver == "direct":
            blas.dger(1.0, u, v, a=self.matrix, overwrite_a=1)
        else:
            S = self.matrix
            blas.dgemv(1.0, S, u, beta=0.0, y=self.z, overwrite_y=1)           # z = A^{-1} u
            blas.dgemv(1.0, S, v, beta=0.0, y=self.w, trans=1, overwrite_y=1)  # w = A^{-T} v
            d = 1.0 + blas.ddot(v, self.z)
            if d != 0.0 and math.isfinite(d):
                blas.dger(-1.0 / d, self.z, self.w, a=S, overwrite_a=1)
            else:
                self.failed += 1
        blas.daxpy(u, self.b, a=r)

    def solve(self) -> None:
        if self.solver == "direct":
            lu_piv = lu_factor(self.matrix, check_finite=False)
            self.theta[:] = lu_solve(lu_piv, self.b, check_finite=False)
        else:
            blas.dgemv(1.0, self.matrix, self.b, beta=0.0, y=self.z, overwrite_y=1)
            self.theta[:] = self.z

    # the whole learning step (Table 3 lines 8-19 with a dictionary that has stopped growing)
    def update(self, s: np.ndarray, a: float, r: float, s2: np.ndarray) -> None:
        k = self.kernel(s, self.k)
        if k.max() < MU0:  # coherence (18) would admit s: not part of this benchmark
            raise RuntimeError("the reference dictionary would grow; the benchmark states must stay in the box")
        u = self.product(k, a, self.u)
        k2 = self.kernel(s2, self.k2)
        a2 = self.greedy_from_kernel(k2)
        phi2 = self.product(k2, a2, self.phi2)
        v = self.v
        np.multiply(phi2, -GAMMA, out=v)
        v += u
        self.rank_one(u, v, r)
        self.steps += 1
        if self.steps % K_THETA == 0:
            self.solve()


def greedy_vectorised(grid: np.ndarray, neg_half_inv_sigma: np.ndarray, theta_blocks: np.ndarray,
                      states: np.ndarray, buf3: np.ndarray, kmat: np.ndarray) -> np.ndarray:
    """Greedy actions of all rows of `states` at once (the 35 score states)."""
    np.subtract(states[:, None, :], grid[None, :, :], out=buf3)
    np.square(buf3, out=buf3)
    np.dot(buf3, neg_half_inv_sigma, out=kmat)
    np.exp(kmat, out=kmat)
    c = kmat @ theta_blocks  # (K, 3)
    c0, c1, c2 = c[:, 0], c[:, 1], c[:, 2]
    v_lo = c0 - c1 + c2
    v_hi = c0 + c1 + c2
    with np.errstate(divide="ignore", invalid="ignore"):
        x = -c1 / (4.0 * c2)
    inside = (c2 != 0.0) & (x > -1.0) & (x < 1.0)
    v_x = np.where(inside, c0 + c1 * x + c2 * (2.0 * x * x - 1.0), -np.inf)
    best = np.where(v_x > v_lo, x, -1.0)
    best_value = np.maximum(v_lo, v_x)
    best = np.where(v_hi > best_value, 1.0, best)
    best = np.where((c1 == 0.0) & (c2 == 0.0), 0.0, best)
    return LO + 0.5 * (best + 1.0) * (HI - LO)


def score_states() -> np.ndarray:
    angles = [-PI, -PI / 2, 0.0, PI / 2, PI]
    speeds = [-10 * PI, -3 * PI, -PI, 0.0, PI, 3 * PI, 10 * PI]
    return np.array([[a, w] for a in angles for w in speeds])


# ------------------------------------------------------------------------------------ timing

class Plan:
    def __init__(self, budget_s: float = 0.25, min_reps: int = 30, max_reps: int = 20000,
                 warmup_s: float = 0.02, min_warmup: int = 3):
        self.budget_s, self.min_reps, self.max_reps = budget_s, min_reps, max_reps
        self.warmup_s, self.min_warmup = warmup_s, min_warmup


def summarise(ns: np.ndarray) -> Dict[str, float]:
    if ns.size == 0:
        return {"reps": 0}
    s = np.sort(ns)

    def rank(q):
        k = int(math.ceil(q * s.size))
        return float(s[min(s.size - 1, max(k, 1) - 1)]) * 1e-3

    return {"reps": int(s.size), "min_us": float(s[0]) * 1e-3, "p50_us": rank(0.5), "p99_us": rank(0.99),
            "max_us": float(s[-1]) * 1e-3, "mean_us": float(s.mean()) * 1e-3}


def time_calls(op: Callable[[int], object], plan: Plan, multiple: int = 1, per_call_divisor: float = 1.0,
               max_reps: Optional[int] = None, raw: Optional[list] = None) -> Dict[str, float]:
    """Times op(i) call by call with time.perf_counter_ns (warm-up first); latencies in a
    preallocated array. per_call_divisor turns a batched call into a per-item latency."""
    clock = time.perf_counter_ns
    i, warm_ns = 0, 0
    start = clock()
    while i < plan.min_warmup or (clock() - start) < plan.warmup_s * 1e9:
        t0 = clock()
        op(i)
        warm_ns += clock() - t0
        i += 1
        if i >= 100000:
            break
    per_call_s = max(warm_ns / i, 1.0) * 1e-9
    cap = plan.max_reps if max_reps is None else min(max_reps, plan.max_reps)
    reps = int(plan.budget_s / per_call_s)
    reps = max(min(plan.min_reps, cap), min(reps, cap))
    if multiple > 1:
        reps = -(-reps // multiple) * multiple
    samples = np.empty(reps, dtype=np.float64)
    for r in range(reps):
        t0 = clock()
        op(i)
        samples[r] = clock() - t0
        i += 1
    if raw is not None:
        raw.append(samples.copy())
    return summarise(samples / per_call_divisor)


def timer_overhead() -> float:
    clock = time.perf_counter_ns
    samples = np.empty(100000)
    for r in range(samples.size):
        t0 = clock()
        samples[r] = clock() - t0
    return float(np.median(samples))


# ------------------------------------------------------------------------- agreement with C++

def check_against_core(problem: Dict[str, np.ndarray], steps: int = 60) -> Dict[str, object]:
    """Runs the same transitions through lspi._core's Aolspi (if importable) and the reference
    and returns the largest relative difference of theta, per solver."""
    try:
        from lspi import _core  # type: ignore
    except Exception as exc:  # the package is optional for the benchmark
        return {"available": False, "reason": repr(exc)}
    out: Dict[str, object] = {"available": True, "steps": steps}
    n = problem["theta0"].size
    for solver in ("direct", "sherman-morrison"):
        core = _core.Aolspi(2, _core.ChebyshevActions(LO, HI, M), problem["sigma"],
                            _core.LearningParameters(GAMMA, 1.0, K_THETA, 7, solver),
                            _core.DictionaryParameters("coherence", MU0, 1.0))
        core.restore_dictionary(problem["grid"])  # (|D|, 2): one point per row
        if solver == "direct":
            core.restore_system(np.eye(n), np.zeros(n), problem["theta0"], 0)
        else:
            core.restore_system(np.eye(n), np.zeros(n), problem["theta0"], 0, True, np.ones(n))
        ref = ReferenceAolspi(problem["grid"], problem["sigma"], problem["theta0"], solver)
        for t in range(steps):
            s, a, r, s2 = problem["s"][t], float(problem["a"][t]), float(problem["r"][t]), problem["s2"][t]
            core.update(s, a, r, s2, False)
            ref.update(s, a, r, s2)
        theta_core = np.asarray(core.theta)
        scale = max(1e-300, float(np.max(np.abs(ref.theta))))
        out[solver] = {"max_rel_diff_theta": float(np.max(np.abs(theta_core - ref.theta)) / scale),
                       "dictionary_size": int(core.dictionary_size)}
    return out


# ------------------------------------------------------------------------------------ the run

def run_size(entries: int, plan: Plan, core_greedy: bool = True, log=print) -> List[Dict[str, object]]:
    problem = make_problem(entries, seed=4321 + entries)
    n = P * entries
    rows: List[Dict[str, object]] = []

    def add(op: str, solver: str, stats: Dict[str, float], impl: str = "numpy", **extra):
        row = {"op": op, "solver": solver, "impl": impl, "entries": entries, "n": n}
        row.update(stats)
        row.update(extra)
        rows.append(row)
        log(f"  {impl:<6} {op:<24} {solver:<17} n={n:5d}  p50 {stats.get('p50_us', float('nan')):10.3f} us"
            f"  p99 {stats.get('p99_us', float('nan')):10.3f} us  ({stats.get('reps', 0)} reps)")

    S, A, R, S2 = problem["s"], problem["a"], problem["r"], problem["s2"]
    states = [S[t].copy() for t in range(POOL)]
    next_states = [S2[t].copy() for t in range(POOL)]
    actions = [float(x) for x in A]
    rewards = [float(x) for x in R]

    # the memory pass, for comparison with C++'s
    mat = np.asfortranarray(np.random.default_rng(1).uniform(-1, 1, (n, n)))
    c, ci = 1.0000001, 1.0 / 1.0000001

    def pass_op(i):
        nonlocal mat
        mat *= ci if i & 1 else c

    add("memory_pass", "-", time_calls(pass_op, plan), bytes=16.0 * n * n)
    del mat

    ref = ReferenceAolspi(problem["grid"], problem["sigma"], problem["theta0"], "direct")
    phi = np.empty(n)
    add("kernel_vector", "-", time_calls(lambda i: ref.kernel(states[i % POOL], ref.k), plan))
    add("features", "-", time_calls(lambda i: ref.features(states[i % POOL], actions[i % POOL], phi), plan))
    add("greedy", "-", time_calls(lambda i: ref.greedy(states[i % POOL]), plan))

    # greedy over the 35 score states at once, reported per state
    S0 = score_states()
    buf3 = np.empty((S0.shape[0], entries, 2))
    kmat = np.empty((S0.shape[0], entries))
    batch = time_calls(lambda i: greedy_vectorised(ref.grid, ref.neg_half_inv_sigma, ref.theta_blocks, S0,
                                                   buf3, kmat), plan, per_call_divisor=float(S0.shape[0]))
    add("greedy_vectorised35", "-", batch, batch_size=S0.shape[0])
    # agreement of the vectorised and the one-at-a-time greedy
    vec = greedy_vectorised(ref.grid, ref.neg_half_inv_sigma, ref.theta_blocks, S0, buf3, kmat)
    one = np.array([ref.greedy(s) for s in S0])
    greedy_agree = float(np.max(np.abs(vec - one)))

    # the C++ greedy called from Python through the bindings (for context)
    if core_greedy:
        try:
            from lspi import _core  # type: ignore
            core = _core.Aolspi(2, _core.ChebyshevActions(LO, HI, M), problem["sigma"],
                                _core.LearningParameters(GAMMA, 1.0, K_THETA, 7, "direct"),
                                _core.DictionaryParameters("coherence", MU0, 1.0))
            core.restore_dictionary(problem["grid"])  # (|D|, 2): one point per row
            core.restore_system(np.eye(n), np.zeros(n), problem["theta0"], 0)
            add("greedy", "-", time_calls(lambda i: core.greedy(states[i % POOL]), plan), impl="cpp-py")
            add("greedy_vectorised35", "-", time_calls(lambda i: core.greedy_batch(S0), plan,
                                                       per_call_divisor=float(S0.shape[0])),
                impl="cpp-py", batch_size=S0.shape[0])
            core_vs_ref = float(np.max(np.abs(np.asarray(core.greedy_batch(S0)) - vec)))
            rows[-1]["max_abs_diff_vs_numpy"] = core_vs_ref
        except Exception as exc:  # pragma: no cover - bindings not built
            log(f"  (C++ greedy through the bindings not measured: {exc!r})")

    # pairs (u, v, r) for the isolated rank-one updates
    pairs = []
    for p in range(16):
        t = p * 37
        u = ref.features(states[t], actions[t], np.empty(n))
        a2 = ref.greedy(next_states[t])
        phi2 = ref.features(next_states[t], a2, np.empty(n))
        pairs.append((u, u - GAMMA * phi2, rewards[t]))

    for solver in ("direct", "sherman-morrison"):
        sys_ = ReferenceAolspi(problem["grid"], problem["sigma"], problem["theta0"], solver)
        add("rank_one_update", solver, time_calls(lambda i: sys_.rank_one(*pairs[i % 16]), plan),
            failed_updates=sys_.failed)
        add("policy_improvement", solver, time_calls(lambda i: sys_.solve(), plan))

    for solver in ("direct", "sherman-morrison"):
        agent = ReferenceAolspi(problem["grid"], problem["sigma"], problem["theta0"], solver)

        solved: List[bool] = []

        def step(i, agent=agent, solved=solved):
            t = i % POOL
            agent.update(states[t], actions[t], rewards[t], next_states[t])
            solved.append(agent.steps % K_THETA == 0)

        raw: list = []
        stats = time_calls(step, plan, multiple=K_THETA, raw=raw)
        add("learning_step", solver, stats, failed_updates=agent.failed,
            theta_finite=float(np.all(np.isfinite(agent.theta))))
        samples = raw[0]
        flags = np.array(solved[-samples.size:], dtype=bool)
        add("learning_step[solve]", solver, summarise(samples[flags]))
        add("learning_step[no solve]", solver, summarise(samples[~flags]))

    check = check_against_core(problem)
    rows.append({"op": "_check", "entries": entries, "n": n, "impl": "numpy", "solver": "-",
                 "greedy_vectorised_vs_single_max_abs_diff": greedy_agree, "core_agreement": check})
    if check.get("available"):
        log(f"  agreement with lspi._core after {check['steps']} steps: "
            + ", ".join(f"{s}: max rel diff theta {check[s]['max_rel_diff_theta']:.2e}"
                        for s in ("direct", "sherman-morrison")))
    return rows


def environment_info() -> Dict[str, object]:
    info: Dict[str, object] = {
        "python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
        "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
    }
    try:  # the lspi._core that the "cpp-py" rows and the agreement check use (the installed package)
        from lspi import _core  # type: ignore

        info["lspi_core"] = _core.__file__
        info["lspi_core_mtime"] = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(os.path.getmtime(_core.__file__)))
    except Exception:  # pragma: no cover - the package is optional
        info["lspi_core"] = None
    try:
        cfg = np.show_config(mode="dicts")  # numpy >= 1.25
        blas_cfg = cfg.get("Build Dependencies", {}).get("blas", {})
        info["blas"] = f"{blas_cfg.get('name')} {blas_cfg.get('version')}"
    except Exception:  # pragma: no cover
        pass
    return info


def run(sizes=DEFAULT_SIZES, plan: Optional[Plan] = None, log=print) -> Dict[str, object]:
    plan = plan or Plan()
    started = time.perf_counter()
    rows: List[Dict[str, object]] = []
    for entries in sizes:
        log(f"NumPy reference: |D| = {entries}, n = {P * entries}")
        rows.extend(run_size(int(entries), plan, log=log))
    return {"program": "numpy_reference", "environment": environment_info(),
            "timer_overhead_ns": timer_overhead(), "wall_s": time.perf_counter() - started,
            "config": {"M": M, "k_theta": K_THETA, "gamma": GAMMA, "mu0": MU0, "budget_s": plan.budget_s,
                       "max_reps": plan.max_reps, "min_reps": plan.min_reps},
            "results": rows}


def quick_plan() -> Plan:
    return Plan(budget_s=0.01, min_reps=10, max_reps=500, warmup_s=0.005)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default=",".join(map(str, DEFAULT_SIZES)),
                        help="dictionary sizes |D| (n = 3 |D|), comma-separated")
    parser.add_argument("--budget", type=float, default=None, help="seconds of timed calls per operation")
    parser.add_argument("--repeats", type=int, default=None, help="at most this many timed calls per operation")
    parser.add_argument("--quick", action="store_true", help="a small, fast run (smoke test)")
    parser.add_argument("--out", default=None, help="write JSON here (default: stdout)")
    args = parser.parse_args(argv)
    plan = quick_plan() if args.quick else Plan()
    if args.budget is not None:
        plan.budget_s = args.budget
    if args.repeats is not None:
        plan.max_reps = args.repeats
    sizes = [int(x) for x in args.sizes.split(",") if x]
    result = run(sizes, plan, log=lambda m: print(m, file=sys.stderr))
    text = json.dumps(result, indent=1)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
