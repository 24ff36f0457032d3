"""One LSPI iteration over many logged transitions: the C++ batch learner against NumPy.

One iteration of lspi.Lspi's policy iteration (lspi/batch_learner.hpp) is: the greedy actions (1)
of all next states under theta, the LSTD-Q accumulation A = beta I + Phi^T (Phi - gamma Phi'),
b = Phi^T r (features evaluated, blocked products), and the solve. Measured here on n transitions
(default 10^5) with 244 features (122 Gaussian RBF centres over the car-on-the-hill box times its
two actions, the size of mushroom-rl's car LSPI basis); the NumPy reference does the same
iteration vectorised, in chunks of 10^4 transitions (the whole Phi would take 195 MB), with
OPENBLAS_NUM_THREADS=1, in the same run and on the same data. The data are synthetic (uniform
states, next states a small random move, random actions and rewards): the cost does not depend on
the dynamics. Both results are checked to agree (theta to 1e-8 relative).

    python bench/batch.py                  # n = 10^5, 5 repeats (about half a minute)
    python bench/batch.py --n 20000 --repeats 3

Prints a table and writes bench-results/batch.json.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import write_report  # noqa: E402  (bench/report.py)

REPO = Path(__file__).resolve().parents[1]


def numpy_iteration(S, A, R, S2, T, centers, sigma, values, theta, gamma, beta, chunk=10_000):
    """One LSPI iteration, vectorised NumPy (state-major features phi_S (x) one-hot)."""
    n, N, P = S.shape[0], centers.shape[0], len(values)
    K = N * P
    Amat = beta * np.eye(K)
    b = np.zeros(K)
    theta_by_term = theta.reshape(N, P)
    onehot = (A[:, None] == values[None, :]).astype(float)
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        phi_s = np.exp(-0.5 * (((S[lo:hi, None, :] - centers[None]) ** 2) / sigma).sum(axis=2))
        phi_s2 = np.exp(-0.5 * (((S2[lo:hi, None, :] - centers[None]) ** 2) / sigma).sum(axis=2))
        greedy = np.argmax(phi_s2 @ theta_by_term, axis=1)  # the next states' greedy actions (1)
        Phi = (phi_s[:, :, None] * onehot[lo:hi, None, :]).reshape(hi - lo, K)
        Phi2 = np.zeros((hi - lo, N, P))
        Phi2[np.arange(hi - lo), :, greedy] = phi_s2
        Phi2 = Phi2.reshape(hi - lo, K) * (~T[lo:hi])[:, None]
        Amat += Phi.T @ (Phi - gamma * Phi2)
        b += Phi.T @ R[lo:hi]
    return np.linalg.solve(Amat, b)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--centres", type=int, default=122)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", default=str(REPO / "bench-results" / "batch.json"))
    args = parser.parse_args(argv)

    import lspi
    from lspi import _core

    rng = np.random.default_rng(0)
    n, lo, hi = args.n, np.array([-1.0, -3.0]), np.array([1.0, 3.0])
    S = rng.uniform(lo, hi, (n, 2))
    S2 = np.clip(S + rng.normal(0, 0.05, (n, 2)), lo, hi)
    values = np.array([-4.0, 4.0])
    A = rng.choice(values, n)
    R = rng.normal(0, 1, n)
    T = rng.uniform(size=n) < 0.05
    centers = rng.uniform(lo, hi, (args.centres, 2))
    sigma = np.array([0.05, 0.5])
    gamma, beta = 0.97, 1e-3
    data = lspi.TransitionDataset(S, A, R, S2, T)
    learner = _core.Lspi(centers, sigma, _core.DiscreteActions(values.tolist()), _core.BatchParameters(gamma, beta))
    K = learner.feature_count
    theta = rng.normal(0, 1, K)  # a policy to evaluate that is not all-first-action

    def cpp_iteration():
        next_actions = learner.greedy_next_actions(data._core, theta)
        Amat, b = learner.evaluate_policy(data._core, next_actions)
        return np.linalg.solve(Amat, b)

    rows = {}
    for name, run in (("C++ (lspi.Lspi)", cpp_iteration),
                      ("NumPy reference", lambda: numpy_iteration(S, A, R, S2, T, centers, sigma, values, theta,
                                                                  gamma, beta))):
        times, result = [], None
        for _ in range(args.repeats):
            started = time.perf_counter()
            result = run()
            times.append(time.perf_counter() - started)
        rows[name] = {"seconds": times, "best": min(times), "median": float(np.median(times)), "theta": result}
    a, b = rows["C++ (lspi.Lspi)"]["theta"], rows["NumPy reference"]["theta"]
    agreement = float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))

    # The whole learn() for context: iterations until the policy is stable (or 20).
    started = time.perf_counter()
    learner.learn(data._core)
    learn_seconds = time.perf_counter() - started

    print(f"One LSPI iteration: n = {n} transitions x {K} features ({args.centres} RBFs x 2 actions), "
          f"best / median of {args.repeats}")
    print(f"{'implementation':<20} {'best s':>9} {'median s':>9}")
    for name, row in rows.items():
        print(f"{name:<20} {row['best']:>9.3f} {row['median']:>9.3f}")
    speedup = rows["NumPy reference"]["best"] / rows["C++ (lspi.Lspi)"]["best"]
    print(f"C++ is {speedup:.1f}x faster than NumPy; theta agrees to {agreement:.1e} (relative)")
    print(f"learn(): {len(learner.iterates)} "
          f"iterations in {learn_seconds:.2f} s (converged: {learner.converged})")
    target = rows["C++ (lspi.Lspi)"]["best"] < 1.0
    print(f"target (one iteration of 10^5 x 244 well under 1 s): {'met' if target and n >= 100_000 else 'see n'}")
    if agreement > 1e-8:
        print("ERROR: C++ and NumPy disagree")
        return 1
    write_report(args.out, {
        "benchmark": "batch", "n": n, "features": K, "repeats": args.repeats,
        "rows": {k: {kk: vv for kk, vv in v.items() if kk != "theta"} for k, v in rows.items()},
        "speedup": speedup, "agreement": agreement, "learn_seconds": learn_seconds,
        "learn_iterations": len(learner.iterates), "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
    })
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
