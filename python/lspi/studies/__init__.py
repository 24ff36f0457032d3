"""The reproducible studies of the paper's section 4 (``lspi study NAME``, ``lspi plot DIR``).

=============== ======================================================================================
study           what it reproduces
=============== ======================================================================================
pendulum        Table 5: OLSPI (11x11 grid), OKLSPI (3 actions), AOLSPI with and without extrapolation,
                AOLSPI with Babel; Fig. 4 (|D|), Fig. 5 (placement), Fig. 6 (score (37) with a DP reference)
car-on-hill     Table 4: OKLSPI, Fig. 3 (score (35))
sparsification  Fig. 2: ALD against coherence, |D| and execution time
trust-radius    Fig. 7: AOLSPI with p_e in {0.1, 0.5, 0.9}
extrapolation   Fig. 8: leave-one-out check of the extrapolation (31)-(32)
=============== ======================================================================================

>>> from lspi.studies import run_study, plot                     # doctest: +SKIP
>>> result = run_study("pendulum", out="results/pendulum", runs=2)
>>> print(result.summary_text)

One module per concept: :mod:`~lspi.studies.config` (presets, overrides, validation),
:mod:`~lspi.studies.runner` (one run), :mod:`~lspi.studies.parallel` (processes, Dask),
:mod:`~lspi.studies.results` (files, resume, tables, manifest), :mod:`~lspi.studies.figures`,
:mod:`~lspi.studies.reference` (dynamic programming), :mod:`~lspi.studies.cli`.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import pathlib
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Union

from . import parallel as _parallel
from . import results as _results
from . import runner as _runner
from .config import STUDIES, StudyConfig, preset_text, resolve
from .parallel import Failure
from .results import ResumeError

__all__ = ["STUDIES", "StudyConfig", "StudyResult", "StudyError", "ResumeError", "run_study", "plot", "resolve",
           "preset_text"]

log = logging.getLogger(__name__)
PathLike = Union[str, "os.PathLike[str]"]

_SCORE_NAME = {"pendulum_swingup": "score (37)", "car_on_hill": "score (35)"}


class StudyError(RuntimeError):
    """Some runs of a study failed; the finished ones are stored, and a rerun does only the rest."""

    def __init__(self, message: str, failures: List[Failure]) -> None:
        super().__init__(message)
        self.failures = failures


@dataclass
class StudyResult:
    """What :func:`run_study` did and where it put it."""

    config: StudyConfig
    out: pathlib.Path
    summary: List[Dict[str, Any]]
    summary_text: str
    computed: int
    reused: int
    backend: str
    wall_seconds: float
    files: Dict[str, List[str]] = field(default_factory=dict)
    reference: Optional[Dict[str, Any]] = None


def _reference_hash(params: Mapping[str, Any]) -> str:
    from .. import __version__

    spec = {k: v for k, v in params.items() if k not in ("enabled", "backend")}
    spec["lspi"] = __version__
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def run_study(
    name: str,
    *,
    config: Optional[Union[PathLike, Mapping[str, Any]]] = None,
    out: Optional[PathLike] = None,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    trials: Optional[int] = None,
    full: bool = False,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    backend: Optional[str] = None,
    overwrite: bool = False,
    progress: bool = True,
    figures: bool = True,
) -> StudyResult:
    """Run (or finish) study ``name`` into ``out``; write its tables, manifest and figures.

    Parameters
    ----------
    name : str
        One of :data:`STUDIES`.
    config : path or mapping, optional
        TOML override of the shipped preset.
    out : path, optional
        Output folder (default ``results/<name>``). Finished runs found there are reused.
    runs, seed, trials, full, backend
        Overrides of the preset's size, seed and plant host; ``full`` applies the paper's size.
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        A Dask scheduler address; runs go to its cluster instead of local processes.
    overwrite : bool
        Recompute stored runs made with another configuration instead of refusing.
    progress : bool
        Show progress bars (on a terminal).
    figures : bool
        Draw the figures at the end.

    Raises
    ------
    ValueError
        A bad option or configuration (the message names it); :class:`ResumeError` if ``out`` holds
        runs of another configuration.
    StudyError
        Some runs failed. The others are stored; running the same command again retries only those.
    """
    started = time.perf_counter()
    cfg = resolve(name, config, full=full, runs=runs, seed=seed, trials=trials, backend=backend)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers: expected a positive integer, got {workers!r}")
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
    used_backend = _runner.resolve_backend(cfg.task, cfg.backend)
    store = _results.RunStore(folder)
    seeds = cfg.seeds()
    jobs = [
        _runner.RunJob(cfg.name, cfg.task, used_backend, variant, k, seeds[k], cfg.trials, cfg.steps_per_trial,
                       cfg.eval_every, cfg.clock, cfg.run_hash(variant, k), cfg.analysis,
                       # a killed run resumes from its last checkpoint (local workers share the folder)
                       checkpoint_dir=None if scheduler else str(folder / "checkpoints"))
        for k in range(1, cfg.runs + 1) for variant in cfg.variants
    ]
    done, todo = store.partition(jobs, overwrite=overwrite)
    tasks = [_parallel.Task(job.key, _runner.run_one, job, job.trials) for job in todo]

    reference: Optional[Dict[str, Any]] = None
    ref_hash = None
    if cfg.reference.get("enabled"):
        ref_hash = _reference_hash(cfg.reference)
        stored = None
        if store.reference_path().is_file():
            stored = json.loads(store.reference_path().read_text(encoding="utf-8"))
        if stored is not None and stored.get("config_hash") == ref_hash:
            reference = stored
        else:
            params = dict(cfg.reference, backend=used_backend)
            from . import reference as _reference

            tasks.insert(0, _parallel.Task(("reference",), _reference.compute, params, 0))

    manifest: Dict[str, Any] = {
        "study": cfg.name, "title": cfg.title, "status": "running", **_results.manifest_base(),
        "backend": used_backend, "workers": workers or (_parallel.default_workers() if not scheduler else None),
        "scheduler": scheduler, "config": cfg.to_dict(), "seeds": {str(k): s for k, s in seeds.items()},
        "seed_rule": "run k uses numpy.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, uint32)[0]",
    }
    _results.write_json_atomic(folder / "manifest.json", manifest)
    log.info("%s: %d runs to do, %d already stored in %s", cfg.name, len(todo), len(done), folder)

    def on_result(task: _parallel.Task, result: Any) -> None:
        nonlocal reference
        if task.key == ("reference",):
            reference = dict(result, config_hash=ref_hash)
            _results.write_json_atomic(store.reference_path(), reference)
        else:
            store.save(result)
            # stored: the run's checkpoint has served (a killed study resumes from the stored run)
            _runner.RunCheckpoint.remove_for(None if scheduler else str(folder / "checkpoints"), *task.key)

    bar = _parallel.Progress(len(todo), sum(job.trials for job in todo), enabled=progress, description=cfg.name)
    try:
        failures = _parallel.execute(tasks, on_result, workers=workers, scheduler=scheduler, progress=bar)
    finally:
        bar.close()
    if failures:
        manifest["status"] = "incomplete"
        manifest["failures"] = [{"key": list(f.key), "error": f"{type(f.error).__name__}: {f.error}",
                                 "traceback": f.traceback} for f in failures]
        _results.write_json_atomic(folder / "manifest.json", manifest)
        keys = ", ".join("/".join(str(k) for k in f.key) for f in failures[:5])
        first = failures[0]
        raise StudyError(
            f"{len(failures)} of {len(tasks)} runs failed ({keys}{', ...' if len(failures) > 5 else ''}); "
            f"first error: {type(first.error).__name__}: {first.error}. The {len(tasks) - len(failures)} finished "
            f"runs are stored in {folder}; run the same command again to retry only the failed ones.", failures)

    # Combine every run of this configuration into the tidy tables.
    todo_keys = {job.key for job in todo}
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
                            "backend": stored.get("backend"), "computed_now": job.key in todo_keys})
        loo = stored.get("artifacts", {}).get("leave_one_out")
        if loo:
            for i in range(len(loo["entry"])):
                extrapolation.append({"study": cfg.name, "algorithm": job.variant.label, "run": job.run,
                                      "seed": job.seed, **{k: loo[k][i] for k in loo}})
    files: Dict[str, List[str]] = {"trials": _results.write_table(rows, folder / "trials")}
    if extrapolation:
        files["extrapolation"] = _results.write_table(extrapolation, folder / "extrapolation",
                                                      _results.EXTRAPOLATION_COLUMNS)
    table = _results.read_table(folder / "trials.csv")
    labels = [v.label for v in cfg.variants]
    summary = _results.summarize(table, labels, cfg.figures["ci"])
    text = _results.format_summary(summary, _SCORE_NAME.get(cfg.task, "score"))
    extra = _results.format_extrapolation_summary(extrapolation)
    if extra:
        text += "\n\n" + extra
    if reference is not None:
        text += (f"\n\nDP reference ({reference['grid'][0]}x{reference['grid'][1]} grid, {len(reference['torques'])} "
                 f"torques): score (37) {reference['score_discounted']:.2f} (value iteration, gamma "
                 f"{reference['gamma']:g}), {reference['score_finite_horizon']:.2f} (50-step optimum); "
                 f"u = 0 scores {reference['score_zero']:.2f}")

    manifest.update({
        "status": "complete", "runs": run_records, "summary": summary, "reference": reference,
        "computed_runs": len(todo), "reused_runs": len(done), "wall_seconds": time.perf_counter() - started,
        "files": files,
    })
    _results.write_json_atomic(folder / "manifest.json", manifest)
    if figures:
        files["figures"] = plot(folder)
        manifest["files"] = files
        manifest["wall_seconds"] = time.perf_counter() - started
        _results.write_json_atomic(folder / "manifest.json", manifest)
    return StudyResult(cfg, folder, summary, text, len(todo), len(done), used_backend,
                       time.perf_counter() - started, files, reference)


def plot(out: PathLike) -> List[str]:
    """Redraw the figures of the study saved in ``out`` (see :mod:`lspi.studies.figures`)."""
    from .figures import plot_study

    return plot_study(out)
