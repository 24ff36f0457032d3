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
:mod:`~lspi.studies.runner` (one run), :mod:`~lspi.studies.steps` (the steps of :func:`run_study`),
:mod:`~lspi.studies.parallel` (processes, Dask),
:mod:`~lspi.studies.results` (files, resume, tables, manifest), :mod:`~lspi.studies.figures`,
:mod:`~lspi.studies.reference` (dynamic programming), :mod:`~lspi.studies.cli`.
"""

from __future__ import annotations

import logging
import os
import pathlib
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Union

from . import parallel as _parallel
from . import results as _results
from . import runner as _runner
from . import steps as _steps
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
    folder = _steps.output_folder(cfg, out)
    used_backend = _runner.resolve_backend(cfg.task, cfg.backend)
    store = _results.RunStore(folder)
    # a killed run resumes from its last checkpoint (local workers share the folder)
    checkpoints = None if scheduler else folder / "checkpoints"
    jobs = _steps.run_jobs(cfg, used_backend, checkpoints)
    done, todo = store.partition(jobs, overwrite=overwrite)
    tasks = [_parallel.Task(job.key, _runner.run_one, job, job.trials) for job in todo]
    reference, ref_hash = _steps.stored_reference(cfg, store)
    if cfg.reference.get("enabled") and reference is None:
        from . import reference as _reference

        tasks.insert(0, _parallel.Task(("reference",), _reference.compute, dict(cfg.reference, backend=used_backend), 0))
    manifest = _steps.manifest_start(cfg, used_backend, workers, scheduler)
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
            _runner.RunCheckpoint.remove_for(None if checkpoints is None else str(checkpoints), *task.key)

    bar = _parallel.Progress(len(todo), sum(job.trials for job in todo), enabled=progress, description=cfg.name)
    try:
        failures = _parallel.execute(tasks, on_result, workers=workers, scheduler=scheduler, progress=bar)
    finally:
        bar.close()
    if checkpoints is not None and checkpoints.is_dir() and not any(checkpoints.iterdir()):
        checkpoints.rmdir()  # every run is stored: nothing to resume from
    if failures:
        _steps.record_failures(manifest, folder, failures)
        raise _steps.study_error(failures, len(tasks), folder, StudyError)

    rows, extrapolation, run_records = _steps.combine_runs(cfg, jobs, {job.key for job in todo}, store, folder)
    files: Dict[str, List[str]] = {"trials": _results.write_table(rows, folder / "trials")}
    if extrapolation:
        files["extrapolation"] = _results.write_table(extrapolation, folder / "extrapolation",
                                                      _results.EXTRAPOLATION_COLUMNS)
    summary, text = _steps.summary(cfg, folder, extrapolation, reference, _SCORE_NAME.get(cfg.task, "score"))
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
