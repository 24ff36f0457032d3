"""A study's results on disk: one file per finished run, resume, the tidy tables and the manifest.

Layout of a study folder ``OUT``::

    OUT/runs/<variant-slug>/run-<k>.json   one per finished run, written atomically when it finishes
    OUT/reference.json                     the DP reference (pendulum), with its settings' hash
    OUT/trials.csv, OUT/trials.parquet     the tidy per-trial table of all runs
    OUT/extrapolation.csv, .parquet        the leave-one-out table (extrapolation study)
    OUT/manifest.json                      config, seeds, versions, git revision, machine, timings
    OUT/figures/*.png, *.pdf               the paper's figures

A run file holds the run's ``config_hash`` (sha256 of everything that determines its numbers, see
:meth:`lspi.studies.config.StudyConfig.run_spec`), its seed, its per-trial rows and its artifacts
(the final dictionary, ...). A study started again on the same ``OUT`` reuses every run file whose
hash matches and recomputes only the missing ones; a run file with another hash is an error unless
``overwrite`` is given. Files are written to a temporary name in the same folder, flushed to disk,
and renamed (``os.replace``), so a crash leaves either the whole file or none.
"""

from __future__ import annotations

import csv
import datetime as _dt
import json
import logging
import math
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
from typing import Callable, Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .runner import RunJob

__all__ = ["COLUMNS", "EXTRAPOLATION_COLUMNS", "RunStore", "write_json_atomic", "write_table", "read_table",
           "mean_ci", "summarize", "format_summary", "format_extrapolation_summary", "manifest_base",
           "git_revision", "ResumeError"]

log = logging.getLogger(__name__)
PathLike = Union[str, "os.PathLike[str]"]

#: The tidy per-trial table: column -> type.
COLUMNS: Dict[str, str] = {
    "study": "str", "algorithm": "str", "group": "str", "agent": "str", "sparsification": "str",
    "threshold": "float", "p_e": "float", "run": "int", "seed": "int", "trial": "int", "score": "float",
    "dictionary_size": "int", "feature_count": "int", "steps": "int", "total_reward": "float",
    "terminated": "bool", "failed_solves": "int", "learn_seconds": "float", "eval_seconds": "float",
}

#: The leave-one-out table of the extrapolation study.
EXTRAPOLATION_COLUMNS: Dict[str, str] = {
    "study": "str", "algorithm": "str", "run": "int", "seed": "int", "entry": "int", "term": "int",
    "A_true": "float", "A_est": "float", "b_true": "float", "b_est": "float",
}


class ResumeError(ValueError):
    """Stored runs in the output folder were made with another configuration."""


# --------------------------------------------------------------------------------------- files
def write_json_atomic(path: PathLike, data: Any) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file and ``os.replace``."""
    target = pathlib.Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(data, handle, indent=1, allow_nan=True)
            handle.write("\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _read_json(path: pathlib.Path) -> Optional[Dict[str, Any]]:
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except FileNotFoundError:
        return None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable result file ({exc}); delete it to recompute that run") from None


class RunStore:
    """The per-run result files of one study folder."""

    def __init__(self, out: PathLike) -> None:
        self.out = pathlib.Path(out)

    def path(self, slug: str, run: int) -> pathlib.Path:
        return self.out / "runs" / slug / f"run-{int(run)}.json"

    def load(self, slug: str, run: int) -> Optional[Dict[str, Any]]:
        """The stored result of run ``run`` of variant ``slug``, or None."""
        return _read_json(self.path(slug, run))

    def save(self, result: Mapping[str, Any]) -> pathlib.Path:
        """Store one finished run (atomically); returns its file."""
        slug, run = result["key"]
        path = self.path(slug, run)
        write_json_atomic(path, dict(result))
        return path

    def partition(self, jobs: Sequence[RunJob], overwrite: bool = False) -> Tuple[List[RunJob], List[RunJob]]:
        """(finished, to do): the jobs with a stored run of the same hash, and the others.

        Raises
        ------
        ResumeError
            A stored run has another configuration hash and ``overwrite`` is false.
        """
        done: List[RunJob] = []
        todo: List[RunJob] = []
        stale: List[str] = []
        for job in jobs:
            stored = self.load(*job.key)
            if stored is None:
                todo.append(job)
            elif stored.get("config_hash") == job.config_hash:
                done.append(job)
            else:
                stale.append(f"{job.variant.slug}/run-{job.run}")
                todo.append(job)
        if stale and not overwrite:
            shown = ", ".join(stale[:5]) + (f" and {len(stale) - 5} more" if len(stale) > 5 else "")
            raise ResumeError(
                f"--out: {self.out} holds runs made with another configuration ({shown}); use another --out, "
                "or --overwrite to recompute them")
        return done, todo

    def reference_path(self) -> pathlib.Path:
        return self.out / "reference.json"


# -------------------------------------------------------------------------------------- tables
def _cell(value: Any, kind: str) -> Any:
    if value is None:
        return None
    if kind == "float":
        value = float(value)
        return None if math.isnan(value) else value
    if kind == "int":
        return int(value)
    if kind == "bool":
        return bool(value)
    return str(value)


def write_table(rows: Sequence[Mapping[str, Any]], base: PathLike, columns: Mapping[str, str] = COLUMNS) -> List[str]:
    """Write ``rows`` as ``base.csv`` and (with pyarrow) ``base.parquet``; returns the files written.

    Missing values (NaN) are empty CSV cells and Parquet nulls; floats keep full precision.
    """
    base = pathlib.Path(base)
    base.parent.mkdir(parents=True, exist_ok=True)
    written = []
    fd, tmp = tempfile.mkstemp(prefix=f".{base.name}.", suffix=".csv.tmp", dir=base.parent)
    with os.fdopen(fd, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(list(columns))
        for row in rows:
            cells = []
            for name, kind in columns.items():
                value = _cell(row.get(name), kind)
                cells.append("" if value is None else ("true" if value is True else "false" if value is False
                                                        else repr(value) if kind == "float" else value))
            writer.writerow(cells)
    os.replace(tmp, base.with_suffix(".csv"))
    written.append(str(base.with_suffix(".csv")))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        log.warning("pyarrow is not installed: wrote %s only (pip install 'lspi[studies]' for Parquet)",
                    base.with_suffix(".csv"))
        return written
    types = {"str": pa.string(), "float": pa.float64(), "int": pa.int64(), "bool": pa.bool_()}
    schema = pa.schema([(name, types[kind]) for name, kind in columns.items()])
    data = {name: [_cell(row.get(name), kind) for row in rows] for name, kind in columns.items()}
    table = pa.table(data, schema=schema)
    fd, tmp = tempfile.mkstemp(prefix=f".{base.name}.", suffix=".parquet.tmp", dir=base.parent)
    os.close(fd)
    pq.write_table(table, tmp)
    os.replace(tmp, base.with_suffix(".parquet"))
    written.append(str(base.with_suffix(".parquet")))
    return written


def read_table(path: PathLike, columns: Mapping[str, str] = COLUMNS) -> Dict[str, np.ndarray]:
    """A table written by :func:`write_table` (the CSV), as one NumPy array per column."""
    parse: Dict[str, Callable[[str], Any]] = {
        "float": lambda s: float(s) if s != "" else math.nan, "int": int, "bool": lambda s: s == "true", "str": str}
    out: Dict[str, List[Any]] = {name: [] for name in columns}
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: not a study table (missing columns {', '.join(missing)})")
        for row in reader:
            for name, kind in columns.items():
                out[name].append(parse[kind](row[name]))
    dtypes = {"float": np.float64, "int": np.int64, "bool": bool, "str": object}
    return {name: np.asarray(values, dtype=dtypes[columns[name]]) for name, values in out.items()}


# ---------------------------------------------------------------------------------- statistics
def mean_ci(values: Iterable[float], kind: str = "t", level: float = 0.95) -> Tuple[float, float]:
    """Mean and half-width of its confidence interval (NaNs ignored).

    ``kind="t"``: Student t with n - 1 degrees of freedom; ``"normal"``: z = 1.96 (level 0.95).
    With fewer than two values the half-width is NaN.
    """
    x = np.asarray([v for v in values if not math.isnan(v)], dtype=np.float64)
    if x.size == 0:
        return math.nan, math.nan
    mean = float(x.mean())
    if x.size < 2:
        return mean, math.nan
    sem = float(x.std(ddof=1) / math.sqrt(x.size))
    if kind == "normal":
        from statistics import NormalDist

        z = NormalDist().inv_cdf(0.5 + level / 2)
    else:
        from scipy import stats

        z = float(stats.t.ppf(0.5 + level / 2, x.size - 1))
    return mean, z * sem


def summarize(table: Mapping[str, np.ndarray], labels: Sequence[str], ci: str = "t") -> List[Dict[str, Any]]:
    """One summary row per algorithm label: runs, final score mean +- CI, mean final |D|, wall time."""
    out = []
    for label in labels:
        mask = table["algorithm"] == label
        if not mask.any():
            continue
        runs = np.unique(table["run"][mask])
        finals, sizes, walls = [], [], []
        for run in runs:
            m = mask & (table["run"] == run)
            last = np.argmax(np.where(m, table["trial"], -1))
            finals.append(float(table["score"][last]))
            sizes.append(float(table["dictionary_size"][last]))
            walls.append(float(np.sum(table["learn_seconds"][m]) + np.sum(table["eval_seconds"][m])))
        mean, half = mean_ci(finals, ci)
        trials = int(np.max(table["trial"][mask]))
        out.append({"algorithm": label, "runs": int(runs.size), "trials": trials, "final_score": mean,
                    "final_score_ci": half, "mean_dictionary_size": float(np.mean(sizes)),
                    "wall_seconds_per_run": float(np.mean(walls)), "wall_seconds_total": float(np.sum(walls))})
    return out


def format_summary(summary: Sequence[Mapping[str, Any]], score_name: str = "score") -> str:
    """A plain-text table of :func:`summarize`'s rows."""
    headers = ["algorithm", "runs", "trials", f"final {score_name} (mean ± 95% CI)", "final |D| (mean)", "s/run"]
    body = []
    for row in summary:
        ci = row["final_score_ci"]
        score = f"{row['final_score']:.2f}" + ("" if math.isnan(ci) else f" ± {ci:.2f}")
        body.append([row["algorithm"], str(row["runs"]), str(row["trials"]), score,
                     f"{row['mean_dictionary_size']:.1f}", f"{row['wall_seconds_per_run']:.2f}"])
    widths = [max(len(h), *(len(r[i]) for r in body)) if body else len(h) for i, h in enumerate(headers)]
    align = ["<", ">", ">", ">", ">", ">"]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(f"{c:{a}{w}}" for c, a, w in zip(cells, align, widths))

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), rule] + [line(r) for r in body])


def format_extrapolation_summary(rows: Sequence[Mapping[str, Any]]) -> str:
    """Per run of the extrapolation study: |D|, correlation and median relative error of the
    leave-one-out estimates of diag(A) and b ("" without rows)."""
    if not rows:
        return ""
    header = ["run", "|D|", "corr diag(A)", "corr b", "med rel err A", "med rel err b"]
    lines = ["leave-one-out check of (31)-(32): correlation and median relative error of the estimates",
             "  ".join(f"{h:>13}" for h in header)]

    def corr(x: np.ndarray, y: np.ndarray) -> float:
        return float(np.corrcoef(x, y)[0, 1]) if x.size > 1 and np.std(x) > 0 and np.std(y) > 0 else math.nan

    def rel(x: np.ndarray, y: np.ndarray) -> float:
        return float(np.median(np.abs(y - x) / np.maximum(np.abs(x), 1e-12)))

    for run in sorted({int(r["run"]) for r in rows}):
        sel = [r for r in rows if r["run"] == run]
        a_t, a_e = np.array([r["A_true"] for r in sel]), np.array([r["A_est"] for r in sel])
        b_t, b_e = np.array([r["b_true"] for r in sel]), np.array([r["b_est"] for r in sel])
        cells = [f"{run:>13}", f"{max(r['entry'] for r in sel):>13}", f"{corr(a_t, a_e):>13.3f}",
                 f"{corr(b_t, b_e):>13.3f}", f"{rel(a_t, a_e):>13.3f}", f"{rel(b_t, b_e):>13.3f}"]
        lines.append("  ".join(cells))
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ manifest
def git_revision() -> Optional[Dict[str, Any]]:
    """The git revision (and whether the tree is dirty) of the lspi source, if it is a git checkout.

    Looked up from the package's folder (editable installs) and then from the current directory
    when that is an lspi checkout.
    """
    here = pathlib.Path(__file__).resolve().parent
    candidates = [here, pathlib.Path.cwd()]
    for folder in candidates:
        try:
            rev = subprocess.run(["git", "-C", str(folder), "rev-parse", "HEAD"], capture_output=True, text=True,
                                 timeout=10)
            if rev.returncode != 0:
                continue
            status = subprocess.run(["git", "-C", str(folder), "status", "--porcelain", "--untracked-files=no"],
                                    capture_output=True, text=True, timeout=10)
            top = subprocess.run(["git", "-C", str(folder), "rev-parse", "--show-toplevel"], capture_output=True,
                                 text=True, timeout=10)
            root = pathlib.Path(top.stdout.strip())
            # Only an lspi checkout counts (not, say, the repository that holds site-packages).
            if not ((root / "pyproject.toml").is_file() and (root / "python" / "lspi" / "__init__.py").is_file()):
                continue
            return {"revision": rev.stdout.strip(), "dirty": bool(status.stdout.strip()),
                    "worktree": top.stdout.strip()}
        except (OSError, subprocess.SubprocessError):
            return None
    return None


def _version(module: str) -> Optional[str]:
    try:
        from importlib.metadata import version

        return version(module)
    except Exception:
        return None


def manifest_base() -> Dict[str, Any]:
    """Versions, revision and machine: the part of a manifest that does not depend on the study."""
    from .. import __version__

    return {
        "lspi_version": __version__,
        "git": git_revision(),
        "python": sys.version.split()[0],
        "packages": {name: _version(name) for name in ("numpy", "scipy", "fmpy", "matplotlib", "pyarrow", "tqdm",
                                                         "dask", "distributed")},
        "machine": {"hostname": platform.node(), "system": platform.system(), "release": platform.release(),
                    "machine": platform.machine(), "processor": platform.processor(), "cpus": os.cpu_count()},
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
