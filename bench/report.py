"""What the Python benchmarks share: timing a call per unit of work, the machine's description,
and writing the JSON report (every benchmark prints a table and writes one)."""

from __future__ import annotations

import json
import os
import pathlib
import platform
import sys
import time
from typing import Any, Callable, Dict, List, Union


def time_per_unit(run: Callable[[], int], repeats: int, warmups: int = 1) -> List[float]:
    """Microseconds per unit of work of ``run`` (which does the work and returns how many units it
    did), once per repeat, after ``warmups`` untimed calls (caches, lazy binding, first uses)."""
    for _ in range(warmups):
        run()
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        units = run()
        out.append((time.perf_counter_ns() - t0) / 1e3 / units)
    return out


def machine() -> Dict[str, Any]:
    """The interpreter, platform, CPU count and load, and the lspi version, for the report."""
    import lspi

    return {"python": sys.version.split()[0], "platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor(), "cpu_count": os.cpu_count(), "load_average": os.getloadavg(),
            "lspi": lspi.__version__}


def write_report(path: Union[str, "os.PathLike[str]"], report: Dict[str, Any]) -> pathlib.Path:
    """Writes ``report`` with the machine's description (:func:`machine`) as indented JSON to
    ``path`` (its folder made if needed), prints where, and returns the path."""
    out = pathlib.Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({**report, "machine": machine()}, indent=2) + "\n")
    print(f"written {out}")
    return out
