"""tests/conftest.py: with LSPI_FAIL_ON_SKIP=1 (scripts/test.sh, CI) a skip fails the pytest run."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
from typing import Optional

import pytest

CONFTEST = pathlib.Path(__file__).resolve().parents[1] / "conftest.py"

SUITE = '''
import pytest

def test_passes():
    pass

def test_needs_a_missing_module():
    pytest.importorskip("lspi_no_such_module")

@pytest.mark.xfail(reason="known", strict=True)
def test_known_failure():
    assert False
'''


def run(tmp_path: pathlib.Path, suite: str, fail_on_skip: Optional[str]) -> subprocess.CompletedProcess:
    """pytest on a folder with tests/conftest.py and one test file, in a fresh process."""
    shutil.copy(CONFTEST, tmp_path / "conftest.py")
    (tmp_path / "test_suite.py").write_text(suite)
    env = {k: v for k, v in os.environ.items() if k != "LSPI_FAIL_ON_SKIP"}
    if fail_on_skip is not None:
        env["LSPI_FAIL_ON_SKIP"] = fail_on_skip
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("value", [None, "0"])
def test_a_skip_is_a_skip_for_a_developer(tmp_path: pathlib.Path, value: Optional[str]) -> None:
    result = run(tmp_path, SUITE, value)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 passed, 1 skipped, 1 xfailed" in result.stdout
    assert "LSPI_FAIL_ON_SKIP" not in result.stdout


def test_with_lspi_fail_on_skip_a_skip_fails_the_run_and_is_named(tmp_path: pathlib.Path) -> None:
    result = run(tmp_path, SUITE, "1")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "LSPI_FAIL_ON_SKIP=1: a skip fails the run" in result.stdout
    listed = result.stdout.split("LSPI_FAIL_ON_SKIP=1: a skip fails the run")[1].splitlines()[1:-1]
    assert len(listed) == 1, listed  # the xfail is an expected failure, not a skip
    assert listed[0].startswith("test_suite.py::test_needs_a_missing_module: ") and "lspi_no_such_module" in listed[0]


def test_with_lspi_fail_on_skip_a_module_skipped_at_import_fails_too(tmp_path: pathlib.Path) -> None:
    result = run(tmp_path, 'import pytest\npytest.importorskip("lspi_no_such_module")\n\ndef test_x():\n    pass\n', "1")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "test_suite.py: Skipped: could not import 'lspi_no_such_module'" in result.stdout


def test_with_lspi_fail_on_skip_a_clean_run_passes(tmp_path: pathlib.Path) -> None:
    result = run(tmp_path, "def test_x():\n    pass\n", "1")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "LSPI_FAIL_ON_SKIP" not in result.stdout
