"""Makes tests/ importable, so that the NumPy oracle (tests/oracle) can be imported as `oracle`.

With LSPI_FAIL_ON_SKIP=1 (set by scripts/test.sh, hence by CI) a session that skipped anything
fails, listing what was skipped and why: in CI every optional dependency is installed, so a skip
means a missing install step, not a test that does not apply. Without it a skip stays a skip.
"""

from __future__ import annotations

import os
import sys
from typing import List, Union

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

_SKIPPED: List[str] = []  # "node id: reason" of every skip of this session


def _fail_on_skip() -> bool:
    return os.environ.get("LSPI_FAIL_ON_SKIP", "") not in ("", "0")


def _record(report: Union[pytest.CollectReport, pytest.TestReport]) -> None:
    # An xfail is reported as skipped too, but it is an expected failure, not a skip.
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _SKIPPED.append(f"{report.nodeid}: {reason}")


def pytest_collectreport(report: pytest.CollectReport) -> None:
    _record(report)  # a module skipped as a whole (e.g. pytest.importorskip at import time)


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    _record(report)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    # OK, or nothing collected because everything was skipped at import time.
    if _fail_on_skip() and _SKIPPED and exitstatus in (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED):
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    if _fail_on_skip() and _SKIPPED:
        terminalreporter.section("LSPI_FAIL_ON_SKIP=1: a skip fails the run", sep="=", red=True)
        for line in _SKIPPED:
            terminalreporter.line(line, red=True)
