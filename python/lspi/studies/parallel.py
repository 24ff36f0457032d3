"""Independent runs in parallel: in this process, a local process pool, or a Dask cluster.

:func:`execute` takes a list of :class:`Task` (a key, a picklable top-level function and its
argument), runs them, and hands each result to ``on_result`` in the calling process as soon as it
arrives, so that the caller can store it before anything else can go wrong. A task that raises
does not stop the others: its error is returned in the list of failures. Interrupting (Ctrl-C)
cancels what has not started and re-raises.

* ``workers == 1`` and no scheduler: one after the other in this process.
* local (default): ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes (default:
  all cores), started with ``spawn`` (no state inherited from the parent, the same imports as a
  fresh interpreter); every finished trial is reported through a queue to the progress bar.
* ``scheduler="tcp://host:port"``: ``dask.distributed.Client(scheduler)``; tasks go to the cluster's
  workers, which must have the same lspi installed. The trial bar advances when a run finishes.
"""

from __future__ import annotations

import logging
import os
import threading
import traceback
from dataclasses import dataclass
from typing import Any, Callable, List, Optional, Sequence, Tuple

__all__ = ["Task", "Failure", "Progress", "execute", "default_workers"]

log = logging.getLogger(__name__)

#: How long to wait for a Dask scheduler before giving up.
DASK_CONNECT_TIMEOUT = "20s"


@dataclass(frozen=True)
class Task:
    """One unit of work: ``function(argument)``; ``trials`` is its weight on the trial bar."""

    key: Tuple[Any, ...]
    function: Callable[[Any], Any]
    argument: Any
    trials: int = 0


@dataclass(frozen=True)
class Failure:
    """A task that raised: its key, the error and the formatted traceback."""

    key: Tuple[Any, ...]
    error: BaseException
    traceback: str


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))  # type: ignore[attr-defined]
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class Progress:
    """Two progress bars (runs, trials) with tqdm, or nothing when disabled or tqdm is missing."""

    def __init__(self, runs: int, trials: int, enabled: bool = True, description: str = "") -> None:
        self._runs = self._trials = None
        self._lock = threading.Lock()
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:  # pragma: no cover - tqdm is in the studies extra
            return
        # disable=None: bars only on a terminal, nothing in logs and pipes
        self._runs = tqdm(total=runs, desc=f"{description} runs".strip(), unit="run", position=0, disable=None,
                          dynamic_ncols=True)
        self._trials = tqdm(total=trials, desc=f"{description} trials".strip(), unit="trial", position=1,
                            disable=None, dynamic_ncols=True, leave=False)

    def trial(self, n: int = 1) -> None:
        if self._trials is not None:
            with self._lock:
                self._trials.update(n)

    def run(self, n: int = 1) -> None:
        if self._runs is not None:
            with self._lock:
                self._runs.update(n)

    def close(self) -> None:
        for bar in (self._trials, self._runs):
            if bar is not None:
                bar.close()


def _logged_failure(key: Any, exc: BaseException) -> "Failure":
    """The failure record of a run, logged as it happens."""
    log.error("run %s failed: %s: %s", key, type(exc).__name__, exc)
    return _failure(key, exc)


def _failure(key: Tuple[Any, ...], exc: BaseException) -> Failure:
    return Failure(key, exc, "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))


def execute(
    tasks: Sequence[Task],
    on_result: Callable[[Task, Any], None],
    *,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    progress: Optional[Progress] = None,
) -> List[Failure]:
    """Run ``tasks``; call ``on_result(task, result)`` here as each finishes; return the failures.

    Parameters
    ----------
    workers : int, optional
        Local processes (default all cores); 1 runs everything in this process.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://127.0.0.1:8786``).
    progress : Progress, optional
        Bars to advance.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers: expected a positive integer, got {workers!r}")
    bar = progress or Progress(0, 0, enabled=False)
    if not tasks:
        return []
    if scheduler:
        return _execute_dask(tasks, on_result, scheduler, bar)
    n = workers or default_workers()
    if n == 1:
        return _execute_serial(tasks, on_result, bar)
    return _execute_local(tasks, on_result, min(n, len(tasks)), bar)


def _execute_serial(tasks: Sequence[Task], on_result: Callable[[Task, Any], None], bar: Progress) -> List[Failure]:
    from . import runner

    failures: List[Failure] = []
    for task in tasks:
        try:
            if task.function is runner.run_one:
                result = runner.run_one(task.argument, on_trial=bar.trial)
            else:
                result = task.function(task.argument)
        except Exception as exc:
            failures.append(_logged_failure(task.key, exc))
            continue
        on_result(task, result)
        bar.run()
    return failures


def _drain(queue: Any, bar: Progress, stop: threading.Event) -> None:
    import queue as _queue

    while not stop.is_set():
        try:
            bar.trial(queue.get(timeout=0.1))
        except _queue.Empty:
            continue
        except (EOFError, OSError, ValueError):  # the queue was closed
            return


def _execute_local(tasks: Sequence[Task], on_result: Callable[[Task, Any], None], workers: int,
                   bar: Progress) -> List[Failure]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    from . import runner

    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    stop = threading.Event()
    drainer = threading.Thread(target=_drain, args=(queue, bar, stop), daemon=True, name="lspi-progress")
    drainer.start()
    failures: List[Failure] = []
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=runner.set_progress_queue,
                               initargs=(queue,))
    interrupted = False
    try:
        futures = {pool.submit(task.function, task.argument): task for task in tasks}
        for future in as_completed(futures):
            task = futures[future]
            try:
                result = future.result()
            except BrokenProcessPool as exc:
                failures.append(_failure(task.key, exc))
                continue
            except Exception as exc:
                failures.append(_logged_failure(task.key, exc))
                continue
            on_result(task, result)
            bar.run()
    except BaseException:  # Ctrl-C (the workers get it too) or an error in on_result: stop at once
        interrupted = True
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        if not interrupted:
            pool.shutdown(wait=True)
        stop.set()
        drainer.join(timeout=5)
        queue.close()
        queue.join_thread()
    return failures


def _execute_dask(tasks: Sequence[Task], on_result: Callable[[Task, Any], None], scheduler: str,
                  bar: Progress) -> List[Failure]:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ValueError("--scheduler: needs dask.distributed (pip install 'lspi[studies]')") from None
    import uuid

    try:
        client = Client(scheduler, timeout=DASK_CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"--scheduler: cannot connect to the Dask scheduler at {scheduler!r}: {exc}") from None
    failures: List[Failure] = []
    tag = uuid.uuid4().hex[:8]
    try:
        futures = {}
        for task in tasks:
            name = "-".join(str(k) for k in task.key)
            future = client.submit(task.function, task.argument, pure=False, key=f"lspi-{name}-{tag}")
            futures[future] = task
        with client.as_current():
            completed = as_completed(list(futures))
        for future in completed:
            task = futures[future]
            try:
                result = future.result()
            except Exception as exc:
                failures.append(_logged_failure(task.key, exc))
                continue
            finally:
                future.release()
            on_result(task, result)
            bar.trial(task.trials)
            bar.run()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        client.close()
    return failures
