"""The steps of :func:`lspi.studies.run_study`, each a function: the output folder, the runs to do,
the stored DP reference, the manifest, failures, the combined tables and the summary."""

from __future__ import annotations

import hashlib
import json
import os
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Set, Tuple, Type, Union

from . import parallel as _parallel
from . import results as _results
from . import runner as _runner
from .config import StudyConfig
from .parallel import Failure

PathLike = Union[str, "os.PathLike[str]"]


def output_folder(cfg: StudyConfig, out: Optional[PathLike]) -> pathlib.Path:
    """``out`` (default ``results/<study>``), made if needed; refused if it is not a folder or
    holds another study's results."""
    folder = pathlib.Path(out) if out is not None else pathlib.Path("results") / cfg.name
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--out: {folder} exists and is not a folder")
    previous = folder / "manifest.json"
    if previous.is_file():
        try:
            other = json.loads(previous.read_text(encoding="utf-8")).get("study")
        except (json.JSONDecodeError, UnicodeDecodeError):
            other = None
        if other is not None and other != cfg.name:
            raise ValueError(f"--out: {folder} holds results of the study {other!r}; use another folder for "
                             f"{cfg.name!r}")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def run_jobs(cfg: StudyConfig, backend: str, checkpoints: Optional[pathlib.Path]) -> List[_runner.RunJob]:
    """Every run of the study: each variant for runs 1..cfg.runs, with the study's seeds."""
    seeds = cfg.seeds()
    return [
        _runner.RunJob(cfg.name, cfg.task, backend, variant, k, seeds[k], cfg.trials, cfg.steps_per_trial,
                       cfg.eval_every, cfg.clock, cfg.run_hash(variant, k), cfg.analysis,
                       checkpoint_dir=None if checkpoints is None else str(checkpoints))
        for k in range(1, cfg.runs + 1) for variant in cfg.variants
    ]


def reference_hash(params: Mapping[str, Any]) -> str:
    """The identity of a DP reference computation (its parameters and the lspi version)."""
    from .. import __version__

    spec = {k: v for k, v in params.items() if k not in ("enabled", "backend")}
    spec["lspi"] = __version__
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def stored_reference(cfg: StudyConfig, store: _results.RunStore) -> Tuple[Optional[Dict[str, Any]], Optional[str]]:
    """(the stored DP reference if it is this configuration's, its hash); (None, None) without one."""
    if not cfg.reference.get("enabled"):
        return None, None
    ref_hash = reference_hash(cfg.reference)
    if store.reference_path().is_file():
        stored = json.loads(store.reference_path().read_text(encoding="utf-8"))
        if stored.get("config_hash") == ref_hash:
            return stored, ref_hash
    return None, ref_hash


def manifest_start(cfg: StudyConfig, backend: str, workers: Optional[int], scheduler: Optional[str]) -> Dict[str, Any]:
    """The manifest of a study that has started."""
    return {
        "study": cfg.name, "title": cfg.title, "status": "running", **_results.manifest_base(),
        "backend": backend, "workers": workers or (_parallel.default_workers() if not scheduler else None),
        "scheduler": scheduler, "config": cfg.to_dict(), "seeds": {str(k): s for k, s in cfg.seeds().items()},
        "seed_rule": "run k uses numpy.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, uint32)[0]",
    }


def record_failures(manifest: Dict[str, Any], folder: pathlib.Path, failures: List[Failure]) -> None:
    manifest["status"] = "incomplete"
    manifest["failures"] = [{"key": list(f.key), "error": f"{type(f.error).__name__}: {f.error}",
                             "traceback": f.traceback} for f in failures]
    _results.write_json_atomic(folder / "manifest.json", manifest)


def study_error(failures: List[Failure], total: int, folder: pathlib.Path, kind: Type[Exception]) -> Exception:
    """The error that says which runs failed, and that the others are stored."""
    keys = ", ".join("/".join(str(k) for k in f.key) for f in failures[:5])
    first = failures[0]
    return kind(  # type: ignore[call-arg]
        f"{len(failures)} of {total} runs failed ({keys}{', ...' if len(failures) > 5 else ''}); "
        f"first error: {type(first.error).__name__}: {first.error}. The {total - len(failures)} finished "
        f"runs are stored in {folder}; run the same command again to retry only the failed ones.", failures)


def combine_runs(cfg: StudyConfig, jobs: List[_runner.RunJob], computed: Set[Tuple[str, int]],
                 store: _results.RunStore, folder: pathlib.Path
                 ) -> Tuple[List[Dict[str, Any]], List[Dict[str, Any]], List[Dict[str, Any]]]:
    """Every stored run of this configuration: (tidy trial rows, leave-one-out rows, run records)."""
    rows: List[Dict[str, Any]] = []
    extrapolation: List[Dict[str, Any]] = []
    run_records = []
    for job in jobs:
        stored = store.load(*job.key)
        assert stored is not None and stored["config_hash"] == job.config_hash
        rows.extend(stored["rows"])
        run_records.append({"algorithm": job.variant.label, "slug": job.variant.slug, "run": job.run,
                            "seed": job.seed, "file": str(store.path(*job.key).relative_to(folder)),
                            "config_hash": job.config_hash, "wall_seconds": stored.get("wall_seconds"),
                            "backend": stored.get("backend"), "computed_now": job.key in computed})
        loo = stored.get("artifacts", {}).get("leave_one_out")
        if loo:
            for i in range(len(loo["entry"])):
                extrapolation.append({"study": cfg.name, "algorithm": job.variant.label, "run": job.run,
                                      "seed": job.seed, **{k: loo[k][i] for k in loo}})
    return rows, extrapolation, run_records


def summary(cfg: StudyConfig, folder: pathlib.Path, extrapolation: List[Dict[str, Any]],
            reference: Optional[Dict[str, Any]], score_name: str) -> Tuple[List[Dict[str, Any]], str]:
    """(the per-variant summary, its text) from the trials table written in ``folder``."""
    table = _results.read_table(folder / "trials.csv")
    rows = _results.summarize(table, [v.label for v in cfg.variants], cfg.figures["ci"])
    text = _results.format_summary(rows, score_name)
    extra = _results.format_extrapolation_summary(extrapolation)
    if extra:
        text += "\n\n" + extra
    if reference is not None:
        text += (f"\n\nDP reference ({reference['grid'][0]}x{reference['grid'][1]} grid, {len(reference['torques'])} "
                 f"torques): score (37) {reference['score_discounted']:.2f} (value iteration, gamma "
                 f"{reference['gamma']:g}), {reference['score_finite_horizon']:.2f} (50-step optimum); "
                 f"u = 0 scores {reference['score_zero']:.2f}")
    return rows, text
