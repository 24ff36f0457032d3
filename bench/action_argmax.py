#!/usr/bin/env python3
"""The greedy step over vector actions (issue 14): C++ certified maximisation against a NumPy grid.

Builds bench/action_argmax.cpp (target ``lspi_action_argmax``, into build/bench as bench/run.py
does), runs it, and measures in the same run the NumPy reference: the maximum of the same kind of
random Chebyshev series over a grid of the action box (201 points per axis for d_a = 2, 41 for
d_a = 3, vectorised with one table of T_j per axis). The grid gives no certificate and is coarser
than the C++ result's tolerance; it is the obvious way to do the greedy step in NumPy.

    python bench/action_argmax.py [--sets 2000] [--repeats 5] [--out bench-results/action_argmax.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from report import write_report  # noqa: E402  (bench/report.py)
from run import build  # noqa: E402


def terms(dims: int, degree: int, basis: str):
    top = [degree if a < dims else 0 for a in range(3)]
    return [(i, j, k) for i in range(top[0] + 1) for j in range(top[1] + 1) for k in range(top[2] + 1)
            if basis == "tensor" or i + j + k <= degree]


def numpy_grid_us(dims: int, degree: int, basis: str, sets: int) -> float:
    """Microseconds per grid maximisation of a random series (the NumPy reference)."""
    points = 201 if dims == 2 else 41
    x = np.linspace(-1.0, 1.0, points)
    table = np.cos(np.outer(np.arange(degree + 1), np.arccos(x)))  # T_j(x_g), (M+1) x points
    rng = np.random.default_rng(1)
    index = terms(dims, degree, basis)
    started = time.perf_counter()
    for _ in range(sets):
        dense = np.zeros((degree + 1,) * dims)
        for c, t in zip(rng.uniform(-1.0, 1.0, len(index)), index):
            dense[t[:dims]] = c
        if dims == 2:
            values = table.T @ dense @ table
        else:
            values = np.einsum("ijk,ia,jb,kc->abc", dense, table, table, table, optimize=True)
        values.max()
    return (time.perf_counter() - started) / sets * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sets", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--numpy-sets", type=int, default=200)
    parser.add_argument("--build-dir", type=Path, default=HERE.parent / "build" / "bench")
    parser.add_argument("--out", type=Path, default=HERE.parent / "bench-results" / "action_argmax.json")
    args = parser.parse_args()
    binary = build(args.build_dir, 2, "lspi_action_argmax")
    cpp = json.loads(subprocess.run([str(binary), "--sets", str(args.sets), "--repeats", str(args.repeats)],
                                    check=True, capture_output=True, text=True).stdout)
    print(f"Greedy step over [-1, 1]^d_a: C++ ({cpp['sets']} random series x {args.repeats}; certified to "
          f"{cpp['tolerance']:g} where not exact) against a NumPy grid search ({args.numpy_sets} series)")
    header = f"{'d_a':>3} {'M':>2} {'basis':<13} {'terms':>5} {'method':<16} {'mean us':>9} {'p99 us':>9} {'max us':>9} {'gap':>8} {'NumPy grid us':>13} {'NumPy/C++':>9}"
    print(header)
    print("-" * len(header))
    for row in cpp["rows"]:
        row["numpy_grid_us"] = numpy_grid_us(row["dims"], row["degree"], row["basis"], args.numpy_sets)
        method = "closed form" if row["exact"] else "branch and bound"
        print(f"{row['dims']:>3} {row['degree']:>2} {row['basis']:<13} {row['terms']:>5} {method:<16} {row['mean_us']:>9.3f} "
              f"{row['p99_us']:>9.3f} {row['max_us']:>9.1f} {row['largest_gap']:>8.1e} {row['numpy_grid_us']:>13.1f} "
              f"{row['numpy_grid_us'] / row['mean_us']:>9.1f}")
    write_report(args.out, {"benchmark": "action_argmax", "cpp": cpp, "numpy_sets": args.numpy_sets})
    return 0


if __name__ == "__main__":
    sys.exit(main())
