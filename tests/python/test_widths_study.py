"""`lspi study widths` (lspi.studies.widths): its scores are the tasks' scores, its rows are written
as runs end, its normalisation puts the best grid width at 1."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import lspi
from lspi.studies import widths as study
from lspi.studies.cli import main
from lspi.tasks import make_environment, score


@pytest.mark.parametrize("plant,task", [("pendulum", "pendulum_swingup"), ("car", "car_on_hill")])
def test_the_rollout_score_is_the_task_score(plant, task):
    env = make_environment(task)
    agent = lspi.Aolspi.from_env(env, width=0.1, seed=2)
    agent.learn(env, 3, 20)
    assert study._rollout_score(plant, make_environment(task), agent.greedy) == pytest.approx(score(agent, env),
                                                                                               rel=1e-12)


def test_a_small_car_study_writes_rows_a_table_and_a_figure(tmp_path):
    result = study.run_widths({"car": 2}, plants=("car",), out=str(tmp_path), workers=1, progress=False)
    assert result["computed"] == 2 * (len(study.GRID) + 1) and result["figure"] is not None
    with open(tmp_path / "results.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2 * (len(study.GRID) + 1)
    assert {r["variant"] for r in rows} == {str(w) for w in study.GRID} | {"automatic"}
    assert all(np.isfinite(float(r["score"])) for r in rows)
    table = (tmp_path / "summary.md").read_text()
    means = {w: np.mean([float(r["score"]) for r in rows if r["variant"] == str(w)]) for w in study.GRID}
    best = max(means, key=means.get)
    assert f"| {best} | " in table and "| 1.00 |" in table.split(f"| {best} | ", 1)[1].split("\n", 1)[0] + "|"
    assert (tmp_path / "widths.png").is_file()


def test_the_cli_refuses_bad_runs(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["study", "widths", "--runs", "0"])
    assert exit_info.value.code == 2 and "--runs" in capsys.readouterr().err


def test_a_rerun_reuses_the_finished_rows_and_options_it_lacks_are_refused(tmp_path, capsys):
    first = study.run_widths({"car": 1}, plants=("car",), out=str(tmp_path), workers=1, progress=False, trials={"car": 5})
    assert first["computed"] == len(study.GRID) + 1 and all(r["trials"] == 5 for r in first["rows"])
    # A kill leaves a partial row at the end: it is recomputed, the others are reused.
    with open(tmp_path / "results.csv", "a") as handle:
        handle.write("car,0.1,1,")
    again = study.run_widths({"car": 1}, plants=("car",), out=str(tmp_path), workers=1, progress=False, trials={"car": 5})
    assert again["computed"] == 0 and again["reused"] == len(study.GRID) + 1
    assert sorted(r["score"] for r in again["rows"]) == sorted(r["score"] for r in first["rows"])
    for option in (["--backend", "fmpy"], ["--config", "x.toml"]):
        assert main(["study", "widths", "--out", str(tmp_path), *option]) == 2
        assert option[0] in capsys.readouterr().err
