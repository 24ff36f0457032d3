#!/usr/bin/env python3
"""The vector-action agents (issue 14) at |D| = 121: greedy action and learning step, C++ against NumPy.

Builds bench/vector_agents_bench.cpp (target ``lspi_vector_agents_bench``, into build/bench as
bench/run.py does) and runs it; measures in the same run the NumPy reference of the same
operations: the kernel vector over the 121 centres, the coefficients c_t = k^T Theta_t (7), and the
maximisation over the action box on a grid (201 points per axis: NumPy has no certified
maximiser; the grid is the obvious way), and the learning step (features by np.kron, the greedy
next action on the grid, A += u v^T by BLAS dger in place, theta by np.linalg.solve every 5 steps,
or the Sherman-Morrison update of A^{-1}). Target (issue 14): greedy action for d_a = 2, M = 2 at
|D| = 121 <= 1 us.

    python bench/vector_agents.py [--budget 0.25] [--out bench-results/vector_agents.json]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import subprocess
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402
from scipy.linalg.blas import dger  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from report import write_report  # noqa: E402  (bench/report.py)
from run import build  # noqa: E402

SIGMA = np.array([0.2, 50.0])
GRID_POINTS = 201


def centres() -> np.ndarray:
    axes = [np.linspace(-3.14, 3.14, 11), np.linspace(-47.0, 47.0, 11)]
    return np.array(list(itertools.product(*axes)))


def basis_table(dims: int, basis: str):
    """psi_t at every grid point of [-3, 3]^d_a (P x G) and the grid's actions (G x d_a)."""
    x = np.linspace(-1.0, 1.0, GRID_POINTS)
    cheb = np.cos(np.outer(np.arange(3), np.arccos(x)))  # T_0..T_2 on the axis
    terms = [t for t in itertools.product(range(3), repeat=dims) if basis == "tensor" or sum(t) <= 2]
    grid = np.array(list(itertools.product(range(GRID_POINTS), repeat=dims)))
    table = np.array([np.prod([cheb[t[i], grid[:, i]] for i in range(dims)], axis=0) for t in terms])
    return table, 3.0 * x[grid], terms


def psi(action: np.ndarray, terms) -> np.ndarray:
    abar = np.clip(action / 3.0, -1.0, 1.0)
    cheb = np.cos(np.outer(np.arange(3), np.arccos(abar)))
    return np.array([np.prod([cheb[t[i], i] for i in range(len(t))]) for t in terms])


def numpy_case(dims: int, basis: str, solver: str, reps: int) -> dict:
    c = centres()
    table, grid_actions, terms = basis_table(dims, basis)
    p = len(terms)
    n = c.shape[0] * p
    rng = np.random.default_rng(3)
    theta = rng.uniform(-1.0, 1.0, n)
    states = np.column_stack([rng.uniform(-3.1, 3.1, 256), rng.uniform(-47.0, 47.0, 256)])
    half_inverse = 0.5 / SIGMA

    def kernel(s):
        return np.exp(-((c - s) ** 2) @ half_inverse)

    def greedy(s, th):
        coefficients = kernel(s) @ th.reshape(-1, p)
        return grid_actions[int(np.argmax(coefficients @ table))]

    started = time.perf_counter()
    for i in range(reps):
        greedy(states[i % 256], theta)
    greedy_us = (time.perf_counter() - started) / reps * 1e6

    A = np.asfortranarray(np.eye(n) * 1e-3)  # A, or A^{-1} under Sherman-Morrison
    if solver == "sherman-morrison":
        A = np.asfortranarray(np.eye(n) * 1e3)
    b = np.zeros(n)
    started = time.perf_counter()
    for i in range(reps):
        s = states[i % 256]
        s2 = s + np.array([0.01, 0.0])
        u = np.kron(kernel(s), psi(rng.uniform(-3.0, 3.0, dims), terms))
        v = u - 0.98 * np.kron(kernel(s2), psi(greedy(s2, theta), terms))
        b += u * -float(s @ s)
        if solver == "direct":
            A = dger(1.0, u, v, a=A, overwrite_a=True)
            if (i + 1) % 5 == 0:
                theta = np.linalg.solve(A, b)
        else:
            au = A @ u
            va = v @ A
            A = dger(-1.0 / (1.0 + v @ au), au, va, a=A, overwrite_a=True)
            if (i + 1) % 5 == 0:
                theta = A @ b
    step_us = (time.perf_counter() - started) / reps * 1e6
    return {"greedy_mean_us": greedy_us, "step_mean_us": step_us, "reps": reps}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--budget", type=float, default=0.25)
    parser.add_argument("--numpy-reps", type=int, default=200)
    parser.add_argument("--build-dir", type=Path, default=HERE.parent / "build" / "bench")
    parser.add_argument("--out", type=Path, default=HERE.parent / "bench-results" / "vector_agents.json")
    args = parser.parse_args()
    binary = build(args.build_dir, 2, "lspi_vector_agents_bench")
    cpp = json.loads(subprocess.run([str(binary), "--budget", str(args.budget)], check=True, capture_output=True,
                                    text=True).stdout)
    print(f"Vector-action OLSPI at |D| = {cpp['entries']} (11 x 11 RBF grid, the kernel look-up of AOLSPI at "
          f"|D| = 121), M = 2, C++ ({cpp['flags']}) against NumPy (grid of {GRID_POINTS} per action axis)")
    head = (f"{'case':<20} {'P':>2} {'n':>5} {'solver':<17} {'greedy p50':>10} {'greedy mean':>11} {'NumPy':>9}"
            f" {'step p50':>9} {'step mean':>9} {'NumPy':>9}")
    print(head)
    print("-" * len(head))
    for row in cpp["rows"]:
        row["numpy"] = numpy_case(row["dims"], row["basis"], row["solver"], args.numpy_reps)
        greedy = (f"{row['greedy_p50_us']:>10.3f} {row['greedy_mean_us']:>11.3f} {row['numpy']['greedy_mean_us']:>9.1f}"
                  if row["solver"] == "direct" else f"{'':>10} {'':>11} {'':>9}")
        print(f"{row['case']:<20} {row['terms']:>2} {row['features']:>5} {row['solver']:<17} {greedy} "
              f"{row['step_p50_us']:>9.1f} {row['step_mean_us']:>9.1f} {row['numpy']['step_mean_us']:>9.1f}")
    target = [r for r in cpp["rows"] if r["dims"] == 2 and r["solver"] == "direct"]
    for r in target:
        verdict = "met" if r["greedy_p50_us"] <= 1.0 else "NOT met"
        print(f"target greedy <= 1 us, {r['case']}: p50 {r['greedy_p50_us']:.3f} us ({verdict})")
    write_report(args.out, {"benchmark": "vector_agents", "cpp": cpp, "numpy_reps": args.numpy_reps})
    return 0


if __name__ == "__main__":
    sys.exit(main())
