"""The README's examples stay true: the Python one runs, the C++ one is examples/cpp/minimal.cpp
(which scripts/test.sh compiles and runs against the installed CMake package)."""

from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def block(heading: str, language: str) -> str:
    match = re.search(rf"## {re.escape(heading)}\n\n```{language}\n(.*?)```", README, re.S)
    assert match, f"README has no {language} block under '{heading}'"
    return match.group(1)


def test_python_example_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # it saves auto.npz and aolspi.lspi
    code = block("Python in 15 lines", "python")
    assert len(code.strip().splitlines()) <= 20
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "aolspi.lspi").is_file() and (tmp_path / "auto.npz").is_file()


def test_cpp_example_is_the_compiled_one():
    assert block("C++ in 15 lines", "cpp") == (ROOT / "examples" / "cpp" / "minimal.cpp").read_text(encoding="utf-8")


def test_running_plant_example_runs():
    section = README.split("## Learning on a real plant", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "README's 'Learning on a real plant' has no python block"
    namespace: dict = {}
    exec(compile(match.group(1), "README.md", "exec"), namespace)
    learner = namespace["learner"]
    assert learner.total_steps > 0 and sum(h["violations"] for h in learner.history) == 0
    assert learner.best_validation_score is not None
