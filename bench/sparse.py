"""The local learning step of issue 13 (bench/sparse_bench.cpp) with its NumPy reference, in one run.

Builds ``lspi_sparse_bench`` (CMake, Release, into build/bench unless --bench-binary is given),
runs it at |D| = 10^3, 3 x 10^3 and 10^4 (4-D state, M = 2, a Wendland kernel with ~30 entries
active per state), times the same kernel vector and the dense rank-one update in NumPy in this
process, prints one table with the ratios and writes everything to bench-results/sparse.json. A
second table gives the learning step with the theta options of sparse_theta.hpp (iLSTD's TD and
theta parts timed step by step, separately and together; one BiCGSTAB + incomplete-LU call), the
agent's own step (``SparseAolspi``: ``act`` then ``update`` with iLSTD, the online loop's learning
step, which also reuses k(s') for the next step), with NumPy's argmax |mu| (iLSTD's O(n) greedy
choice) beside it.

    python bench/sparse.py [--sizes 1000,3000,10000] [--solve-max 1000] [--ilstd-updates 2]
                           [--stream random|trajectory|both] [--bench-binary PATH] [--out FILE]

Two streams of transitions are timed (``--stream both``, the default): independent random states,
each step touching a fresh part of A (the worst case for the caches), and one trajectory,
s_{t+1} = s'_t, as a running plant gives them (the online case).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import write_report  # noqa: E402  (bench/report.py)

REPO = Path(__file__).resolve().parent.parent


def build(build_dir: Path) -> Path:
    cmake = shutil.which("cmake")
    if cmake is None:
        raise SystemExit("sparse.py: cmake not found (or pass --bench-binary)")
    subprocess.run([cmake, "-S", str(REPO), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                    "-DLSPI_BUILD_BENCHMARKS=ON"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([cmake, "--build", str(build_dir), "--target", "lspi_sparse_bench", "-j2"], check=True)
    return build_dir / "bench" / "lspi_sparse_bench"


def percentiles(ns: List[float]) -> Dict[str, float]:
    us = np.sort(np.asarray(ns)) * 1e-3
    rank = lambda q: float(us[min(len(us) - 1, max(0, math.ceil(q * len(us)) - 1))])  # noqa: E731
    return {"reps": len(us), "p50_us": rank(0.5), "p99_us": rank(0.99), "mean_us": float(us.mean())}


def wendland(r: np.ndarray, d: int) -> np.ndarray:
    l = d // 2 + 2  # noqa: E741 - Wendland's l
    return np.where(r < 1.0, np.maximum(1.0 - r, 0.0) ** (l + 1) * ((l + 1) * r + 1.0), 0.0)


def numpy_reference(entries: int, radius: float, reps: int = 300) -> Dict[str, Any]:
    """The kernel vector by a vectorised full scan, and (at n = 3 |D| <= 3000) the dense A += u v^T."""
    rng = np.random.default_rng(entries)
    points = rng.uniform(-1.0, 1.0, (entries, 4))
    queries = rng.uniform(-0.9, 0.9, (reps, 4))
    ns = []
    for q in queries:
        t0 = time.perf_counter_ns()
        k = wendland(np.sqrt(((points - q) ** 2).sum(axis=1)) / radius, 4)
        ns.append(time.perf_counter_ns() - t0)
    out: Dict[str, Any] = {"kernel_vector_full_scan": percentiles(ns), "active_mean": float(np.count_nonzero(k))}
    n = 3 * entries
    if n <= 3000:
        a = np.zeros((n, n))
        u, v = rng.normal(size=n), rng.normal(size=n)
        ns = []
        for _ in range(30):
            t0 = time.perf_counter_ns()
            a += np.outer(u, v)
            ns.append(time.perf_counter_ns() - t0)
        out["dense_rank_one_update"] = percentiles(ns)
    return out


def numpy_greedy_coordinate(entries: int, reps: int = 300) -> Dict[str, Any]:
    """iLSTD's greedy choice in NumPy: argmax |mu| over n = 3 |D| (the O(n) part of its update)."""
    mu = np.random.default_rng(entries).normal(size=3 * entries)
    ns = []
    for _ in range(reps):
        t0 = time.perf_counter_ns()
        j = int(np.argmax(np.abs(mu)))
        mu[j] *= 0.5
        ns.append(time.perf_counter_ns() - t0)
    return percentiles(ns)


def theta_table(rows: List[Dict[str, Any]]) -> None:
    """The learning step with each theta option (the exact solve is the paper's; the others deviate)."""
    print()
    print("Learning step with the theta options (targets at 10^4 with the incremental option: together p50 <= 50 us, "
          "p99 <= 200 us)")
    print(f"{'|D|':>6} | {'iLSTD: TD p50/p99':>19} | {'theta p50/p99':>17} | {'together p50/p99':>18} | "
          f"{'residual':>8} | {'agent act+update p50/p99':>24} | {'NumPy argmax|mu|':>16} | "
          f"{'BiCGSTAB+ILUT 1 call':>22} | {'SparseLU 1 call':>15}")
    for row in rows:
        ilstd, bicg = row["ilstd"], row["bicgstab"]
        ref = numpy_greedy_coordinate(int(row["entries"]))
        row["numpy_greedy_coordinate"] = ref
        bicg_text = "not run" if bicg["call_us"] < 0 else (
            f"{bicg['call_us'] / 1e6:.2f} s, {bicg['iterations']} it" + ("" if bicg["converged"] else " (not conv.)"))
        print(f"{row['entries']:>6} | {ilstd['td_update']['p50_us']:>7.1f} / {ilstd['td_update']['p99_us']:>7.1f} us | "
              f"{ilstd['theta_update']['p50_us']:>6.1f} / {ilstd['theta_update']['p99_us']:>6.1f} us | "
              f"{ilstd['learning_step']['p50_us']:>6.1f} / {ilstd['learning_step']['p99_us']:>7.1f} us | "
              f"{ilstd['relative_residual']:>8.2g} | {agent_text(row):>24} | {ref['p50_us']:>13.1f} us | "
              f"{bicg_text:>22} | {solve_text(row):>15}")


def agent_text(row: Dict[str, Any]) -> str:
    """The agent's own step (SparseAolspi: act, then update with iLSTD), and the growths among them."""
    agent = row.get("agent_step")
    if agent is None:
        return "-"
    step = agent["act_and_update"]
    grown = f", {agent['growths']} gr." if agent["growths"] else ""
    return f"{step['p50_us']:.1f} / {step['p99_us']:.1f} us{grown}"


def solve_text(row: Dict[str, Any]) -> str:
    us = float(row["theta_sparse_lu_us"])
    return "not run" if us < 0 else f"{us / 1e6:.2f} s"


def step_text(row: Dict[str, Any]) -> str:
    """The learning step with the exact solve every K_theta = 5 steps, mean: TD mean + solve / 5."""
    us = float(row["theta_sparse_lu_us"])
    return "-" if us < 0 else f"{(row['td_update']['mean_us'] + us / 5) / 1e3:.0f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="1000,3000,10000")
    parser.add_argument("--bench-binary", type=Path, default=None)
    parser.add_argument("--build-dir", type=Path, default=REPO / "build" / "bench")
    parser.add_argument("--out", type=Path, default=REPO / "bench-results" / "sparse.json")
    parser.add_argument("--solve-max", type=int, default=1000,
                        help="largest |D| at which SparseLU and BiCGSTAB are called once (each takes a minute or "
                             "more at 10^3 on a loaded 2-core machine)")
    parser.add_argument("--ilstd-updates", type=int, default=2, help="iLSTD coordinate updates per step")
    parser.add_argument("--stream", choices=("random", "trajectory", "both"), default="both",
                        help="the transitions timed: independent random states (each step touches a fresh part "
                             "of A: the worst case), one trajectory (s_{t+1} = s'_t, as a running plant gives "
                             "them: the online case), or both, one after the other")
    args = parser.parse_args()
    binary = args.bench_binary or build(args.build_dir)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    streams = ("random", "trajectory") if args.stream == "both" else (args.stream,)
    results = {kind: run_stream(binary, args, kind) for kind in streams}
    print()
    write_report(args.out, {"command": " ".join([Path(sys.argv[0]).name] + sys.argv[1:]), "numpy": np.__version__,
                            "streams": results})


def run_stream(binary: Path, args: argparse.Namespace, kind: str) -> Dict[str, Any]:
    """One run of the C++ bench on the `kind` of stream, its tables printed with the NumPy rows."""
    print(f"\n== stream: {kind}", flush=True)  # before the C++ output, which goes straight to the terminal
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "cpp.json"
        subprocess.run([str(binary), "--sizes", args.sizes, "--solve-max", str(args.solve_max), "--ilstd-updates",
                        str(args.ilstd_updates), "--stream", kind, "--out", str(raw)], check=True)
        cpp: Dict[str, Any] = json.loads(raw.read_text())
    print()
    print(f"{'|D|':>6} {'k':>5} | {'kernel vec C++ index':>20} {'NumPy full scan':>16} {'ratio':>7} | "
          f"{'TD update p50/p99':>18} | {'SparseLU':>10} | {'step mean, solve/5':>18} | {'growth p99':>10} | {'MB':>7}")
    for row in cpp["rows"]:
        ref = numpy_reference(int(row["entries"]), float(row["radius"]))
        row["numpy"] = ref
        kv, np_kv = row["kernel_vector_index"]["p50_us"], ref["kernel_vector_full_scan"]["p50_us"]
        print(f"{row['entries']:>6} {row['active_mean']:>5.1f} | {kv:>17.2f} us {np_kv:>13.1f} us {np_kv / kv:>6.0f}x | "
              f"{row['td_update']['p50_us']:>7.2f} / {row['td_update']['p99_us']:>6.2f} us | "
              f"{solve_text(row):>10} | {step_text(row):>18} | "
              f"{row['growth']['p99_us']:>7.2f} us | {row['memory_mb']:>7.1f}")
        dense = row["dense"]
        note = "measured" if dense["measured"] else "projected from the measured 10^3 row (n^2 update, n^3 LU)"
        line = (f"{'':>6}   dense ({note}): update {dense['update_us']:.0f} us, LU {dense['lu_us'] / 1e6:.2f} s, "
                f"A {dense['A_gb']:.2f} GB")
        if "dense_rank_one_update" in ref:
            line += f"; NumPy A += u v^T {ref['dense_rank_one_update']['p50_us']:.0f} us"
        print(line)
    theta_table(cpp["rows"])
    return cpp


if __name__ == "__main__":
    main()
