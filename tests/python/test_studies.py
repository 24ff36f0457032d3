"""The studies of section 4 (``lspi study``, ``lspi plot``): configuration, runs, resume, Dask, figures.

Every study here is tiny (a few trials of a few steps), so the whole file runs in well under a minute.
"""

from __future__ import annotations

import copy
import importlib.util
import json
import math
import pathlib
from typing import Any, Dict

import lspi
import numpy as np
import pytest
from lspi.studies import ResumeError, StudyError, cli, config, parallel, reference, results, run_study, runner


def _needs(module: str, extra: str) -> pytest.MarkDecorator:
    """Skips only the tests that need an optional module (scripts/test.sh makes any skip fail CI)."""
    missing = importlib.util.find_spec(module) is None
    return pytest.mark.skipif(missing, reason=f"needs {module} (pip install 'lspi[{extra}]')")


#: The figures need matplotlib, the Parquet tables pyarrow; everything else runs without them.
needs_matplotlib = _needs("matplotlib", "studies")
needs_pyarrow = _needs("pyarrow", "studies")

#: A tiny size for every study: 2 runs x 3 trials x 20 steps, a coarse DP grid.
TINY: Dict[str, Any] = {
    "study": {"runs": 2, "trials": 3, "steps_per_trial": 20},
    "reference": {"grid": [21, 21], "torques": 3},
}
TIMING = set(runner.TIMING_COLUMNS)


def tiny(**study: Any) -> Dict[str, Any]:
    doc = copy.deepcopy(TINY)
    doc["study"].update(study)
    return doc


def rows_without_timing(path: pathlib.Path) -> Dict[str, np.ndarray]:
    table = results.read_table(path)
    return {k: v for k, v in table.items() if k not in TIMING}


def assert_same_numbers(a: Dict[str, np.ndarray], b: Dict[str, np.ndarray]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if a[key].dtype == object:
            assert list(a[key]) == list(b[key]), key
        else:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)


# ------------------------------------------------------------------------------------ configuration
@pytest.mark.parametrize("name", list(config.STUDIES))
def test_every_preset_resolves_small_and_full(name):
    small = config.resolve(name)
    full = config.resolve(name, full=True)
    assert small.name == full.name == name
    assert small.variants and full.variants
    assert full.runs * len(full.variants) >= small.runs * len(small.variants)
    assert "[study]" in config.preset_text(name)


def test_pendulum_preset_has_the_values_of_table_5():
    cfg = config.resolve("pendulum", full=True)
    assert (cfg.runs, cfg.trials, cfg.steps_per_trial) == (90, 300, 150)
    by_label = {v.label: v for v in cfg.variants}
    olspi = by_label["OLSPI 11x11 grid"].params
    assert olspi["grid"]["counts"] == [11, 11] and olspi["sigma"] == [0.2, 50.0] and olspi["M"] == 2
    assert olspi["grid"]["high"] == [math.pi, 15 * math.pi]
    oklspi = by_label["OKLSPI"].params
    assert oklspi["sigma"] == [0.2, 50.0, 0.1] and oklspi["actions"] == [-3.0, 0.0, 3.0] and oklspi["mu0"] == 0.5
    assert by_label["AOLSPI"].params["p_e"] == 1.0 and by_label["AOLSPI no extrapolation"].params["p_e"] == 0.0
    assert by_label["AOLSPI Babel"].params["sparsification"] == "babel"
    for v in cfg.variants:
        p = v.params
        assert (p["gamma"], p["epsilon"], p["epsilon_min"], p["k_theta"], p["beta"]) == (0.99, 0.95, 0.05, 5, 1e-3)
    car = config.resolve("car-on-hill", full=True)
    assert (car.runs, car.trials, car.steps_per_trial) == (90, 75, 20)
    p = car.variants[0].params
    assert p["sigma"] == [0.1, 0.2, 0.1] and p["actions"] == [-4.0, 4.0] and p["mu0"] == 0.9 and p["gamma"] == 0.97


def test_sparsification_sweep_spans_the_papers_ranges():
    cfg = config.resolve("sparsification", full=True)
    ald = [v.sweep_value for v in cfg.variants if v.group == "ALD"]
    coherence = [v.sweep_value for v in cfg.variants if v.group == "coherence"]
    assert len(ald) + len(coherence) == 99
    assert ald[0] == pytest.approx(1e-5) and ald[-1] == pytest.approx(10.0)
    assert np.allclose(np.diff(np.log10(ald)), np.diff(np.log10(ald))[0])
    assert coherence[0] == pytest.approx(0.01) and coherence[-1] == pytest.approx(0.99)
    assert np.allclose(np.diff(coherence), np.diff(coherence)[0])
    assert {v.params["sparsification"] for v in cfg.variants if v.group == "ALD"} == {"ald"}
    assert "delta0" in cfg.variants[0].label


def test_override_merges_tables_and_variants_by_label(tmp_path):
    override = tmp_path / "mine.toml"
    override.write_text(
        "[study]\nruns = 7\n\n[agent]\nbeta = 0.01\n\n"
        "[[variants]]\nlabel = \"AOLSPI\"\nmu0 = 0.6\n\n"
        "[[variants]]\nlabel = \"OKLSPI\"\nenabled = false\n\n"
        "[[variants]]\nlabel = \"AOLSPI ald\"\nagent = \"aolspi\"\nsigma = [0.2, 50.0]\naction_range = [-3.0, 3.0]\n"
        "sparsification = \"ald\"\nmu0 = 0.1\n")
    cfg = config.resolve("pendulum", override, seed=5)
    labels = [v.label for v in cfg.variants]
    assert "OKLSPI" not in labels and labels[-1] == "AOLSPI ald"
    assert cfg.runs == 7 and cfg.seed == 5 and cfg.trials == config.resolve("pendulum").trials
    by_label = {v.label: v for v in cfg.variants}
    assert by_label["AOLSPI"].params["mu0"] == 0.6 and by_label["AOLSPI"].params["p_e"] == 1.0
    assert all(v.params["beta"] == 0.01 for v in cfg.variants)
    # precedence: preset < preset's [full] < --config < --config's [full] < command line
    assert config.resolve("pendulum", override, full=True).runs == 7
    assert config.resolve("pendulum", override, full=True).trials == 300
    assert config.resolve("pendulum", {"full": {"study": {"runs": 9}}}, full=True).runs == 9
    assert config.resolve("pendulum", {"full": {"study": {"runs": 9}}}).runs == config.resolve("pendulum").runs
    assert config.resolve("pendulum", override, full=True, runs=2).runs == 2


def test_bad_study_name_is_a_value_error_listing_the_studies():
    with pytest.raises(ValueError, match="pendulum, car-on-hill"):
        config.resolve("pendulm")
    assert config.resolve("car_on_hill").name == "car-on-hill"


@pytest.mark.parametrize("override, message", [
    ({"study": {"trails": 3}}, r"study\.trails"),
    ({"studdy": {}}, r"studdy"),
    ({"variants": [{"label": "AOLSPI", "mu": 0.4}]}, r"variants\['AOLSPI'\]\.mu"),
    ({"variants": [{"label": "OLSPI 11x11 grid", "mu0": 0.4}]}, r"mu0.*'olspi'"),
    ({"study": {"runs": 0}}, r"runs"),
    ({"study": {"backend": "java"}}, r"backend"),
    ({"variants": [{"label": "AOLSPI", "sigma": [0.2]}]}, r"sigma"),
    ({"variants": [{"label": "AOLSPI", "sparsification": "maximal"}]}, r"sparsification"),
    ({"variants": [{"label": "X", "agent": "dqn", "sigma": [1.0, 1.0]}]}, r"agent"),
    ({"reference": {"grid": [2, 2]}}, r"reference\.grid"),
    ({"full": {"study": {"rnus": 3}}}, r"full\.study\.rnus"),
    ({"variants": [{"label": "AOLSPI", "sweep": {"parameter": "mu0", "low": 0.0, "high": 1.0, "count": 3,
                                                 "scale": "log"}}]}, r"sweep"),
])
def test_bad_override_names_the_key(override, message):
    with pytest.raises(ValueError, match=message):
        config.resolve("pendulum", override)


def test_bad_toml_file_is_a_value_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\nruns = 3\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        config.resolve("pendulum", bad)
    with pytest.raises(ValueError, match="no such file"):
        config.resolve("pendulum", tmp_path / "missing.toml")


def test_seeds_are_derived_from_the_base_seed_and_the_run():
    cfg = config.resolve("pendulum", runs=5, seed=3)
    seeds = cfg.seeds()
    assert list(seeds) == [1, 2, 3, 4, 5] and len(set(seeds.values())) == 5
    assert seeds == config.resolve("pendulum", runs=5, seed=3).seeds()
    assert seeds[1] == config.run_seed(3, 1) != config.run_seed(4, 1)
    # the hash of a run does not depend on how many runs the study has
    v = cfg.variants[0]
    assert cfg.run_hash(v, 2) == config.resolve("pendulum", runs=90, seed=3).run_hash(v, 2)


# --------------------------------------------------------------------------------------- analysis
def test_leave_one_out_extrapolation_is_the_weighted_mean_of_the_others():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    sigma = np.array([1.0, 4.0])
    a_diag = np.array([1.0, 10.0, 2.0, 20.0, 3.0, 30.0])  # P = 2 action terms per entry
    b = np.array([-1.0, -2.0, -3.0, -4.0, -5.0, -6.0])
    out = runner.leave_one_out_extrapolation(points, sigma, a_diag, b, p_e=1.0)
    w01, w02 = math.exp(-0.5), math.exp(-0.5)
    assert out["entry"] == [1, 1, 2, 2, 3, 3] and out["term"] == [0, 1, 0, 1, 0, 1]
    assert out["A_est"][0] == pytest.approx((w01 * 2.0 + w02 * 3.0) / (w01 + w02))
    assert out["b_est"][1] == pytest.approx((w01 * -4.0 + w02 * -6.0) / (w01 + w02))
    assert out["A_true"] == list(a_diag) and out["b_true"] == list(b)
    # trust radius 0.5 of the 2 others keeps only the most similar one
    w12 = math.exp(-0.5 * (1.0 + 1.0))  # entry 2 vs 3: dx = 1, dy = 2 -> 1/1 + 4/4
    half = runner.leave_one_out_extrapolation(points, sigma, a_diag, b, p_e=0.5)
    assert half["A_est"][2] == pytest.approx(1.0)  # entry 2: entry 1 (w = e^-0.5) beats entry 3 (w = e^-1)
    assert w12 < w01
    with pytest.raises(ValueError, match="p_e"):
        runner.leave_one_out_extrapolation(points, sigma, a_diag, b, p_e=0.0)


def test_dp_reference_beats_the_zero_policy_and_a_pd_law():
    env = runner.make_environment("pendulum_swingup", runner.resolve_backend("pendulum_swingup", "native"))
    ref = reference.solve(grid=(41, 41), torques=3, env=env)
    pd = reference.policy_score(env, lambda s, t: float(np.clip(-10.0 * s[0] - 0.5 * s[1], -3.0, 3.0)))
    assert ref["converged"]
    assert ref["score_discounted"] > ref["score_zero"] + 100
    assert ref["score_discounted"] >= pd
    assert ref["score_finite_horizon"] >= ref["score_discounted"] - 1e-9
    # the score of u = 0 is the C++ score (37) of an agent with theta = 0 (greedy action 0)
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), M=2)
    assert ref["score_zero"] == pytest.approx(lspi.tasks.score(agent, env), rel=1e-12)


def test_native_backend_falls_back_to_fmpy_with_a_warning(monkeypatch, caplog):
    real = runner.make_environment

    def no_native(task, backend):
        if backend == "native":
            raise ImportError("no native host in this build")
        return real(task, backend)

    monkeypatch.setattr(runner, "make_environment", no_native)
    with caplog.at_level("WARNING"):
        assert runner.resolve_backend("pendulum_swingup", "native") == "fmpy"
    assert "fmpy" in caplog.text and "native" in caplog.text


# ------------------------------------------------------------------------------------ end to end
@pytest.fixture(scope="module")
def pendulum_dir(tmp_path_factory):  # draws the figures: only for tests marked needs_matplotlib
    out = tmp_path_factory.mktemp("pendulum")
    result = run_study("pendulum", config=TINY, out=out, workers=2, progress=False)
    return out, result


@needs_matplotlib
def test_tiny_pendulum_study_writes_tables_manifest_and_figures(pendulum_dir):
    out, result = pendulum_dir
    cfg = result.config
    table = results.read_table(out / "trials.csv")
    assert table["trial"].size == len(cfg.variants) * 2 * 3
    assert set(table["algorithm"]) == {v.label for v in cfg.variants}
    assert np.all(np.isfinite(table["score"])) and np.all(table["steps"] == 20)
    seeds = cfg.seeds()
    assert all(table["seed"][i] == seeds[table["run"][i]] for i in range(table["run"].size))
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["lspi_version"] == lspi.__version__
    assert manifest["seeds"] == {str(k): s for k, s in seeds.items()}
    assert {"machine", "git", "python", "config", "runs", "summary"} <= manifest.keys()
    assert manifest["machine"]["cpus"] >= 1 and manifest["config"]["runs"] == 2
    assert manifest["reference"]["score_discounted"] > manifest["reference"]["score_zero"]
    for name in ("fig6_score", "fig4_dictionary_size", "fig5_basis_placement"):
        for ext in ("png", "pdf"):
            assert (out / "figures" / f"{name}.{ext}").stat().st_size > 1000
    assert "final score (37)" in result.summary_text and "OLSPI 11x11 grid" in result.summary_text
    assert "DP reference" in result.summary_text


@needs_matplotlib
@needs_pyarrow
def test_tiny_pendulum_study_writes_the_same_table_as_parquet(pendulum_dir):
    import pyarrow.parquet as pq

    out, _ = pendulum_dir
    table = results.read_table(out / "trials.csv")
    parquet = pq.read_table(out / "trials.parquet").to_pydict()
    assert parquet["score"] == list(table["score"]) and parquet["algorithm"] == list(table["algorithm"])


@needs_matplotlib
def test_plot_redraws_the_figures_from_saved_results(pendulum_dir, capsys):
    out, _ = pendulum_dir
    figure = out / "figures" / "fig6_score.png"
    figure.unlink()
    assert cli.main(["plot", str(out)]) == 0
    assert figure.stat().st_size > 1000
    assert "fig6_score.png" in capsys.readouterr().out
    assert cli.main(["plot", str(out / "nothing-here")]) == 2


def test_resume_recomputes_only_the_missing_run(tmp_path):
    config_doc = tiny(runs=2, trials=2)
    config_doc["reference"] = {"enabled": False}
    first = run_study("pendulum", config=config_doc, out=tmp_path, workers=1, progress=False, figures=False)
    files = sorted((tmp_path / "runs").rglob("run-*.json"))
    assert len(files) == 2 * len(first.config.variants)
    before = {f: f.stat().st_mtime_ns for f in files}
    table_before = rows_without_timing(tmp_path / "trials.csv")
    victim = tmp_path / "runs" / "aolspi" / "run-2.json"
    victim.unlink()
    second = run_study("pendulum", config=config_doc, out=tmp_path, workers=1, progress=False, figures=False)
    assert (second.computed, second.reused) == (1, len(files) - 1)
    for f in files:
        if f != victim:
            assert f.stat().st_mtime_ns == before[f], f
    assert victim.is_file()
    assert_same_numbers(rows_without_timing(tmp_path / "trials.csv"), table_before)
    # a different configuration in the same folder is refused, unless overwrite is asked for
    with pytest.raises(ResumeError, match="--overwrite"):
        run_study("pendulum", config=tiny(runs=2, trials=3), out=tmp_path, workers=1, progress=False, figures=False)
    # another study's folder is refused
    with pytest.raises(ValueError, match="holds results of the study 'pendulum'"):
        run_study("car-on-hill", config={"study": {"runs": 1, "trials": 1}}, out=tmp_path, workers=1,
                  progress=False, figures=False)
    # more runs of the same configuration reuse the stored ones
    third = run_study("pendulum", config=dict(config_doc, study=dict(config_doc["study"], runs=3)), out=tmp_path,
                      workers=1, progress=False, figures=False)
    assert (third.computed, third.reused) == (len(first.config.variants), len(files))


def test_a_failing_run_keeps_the_finished_runs(tmp_path, monkeypatch):
    config_doc = tiny(runs=3, trials=2)
    config_doc["variants"] = [{"label": v, "enabled": False} for v in
                              ("OLSPI 11x11 grid", "OKLSPI", "OKLSPI continuous actions",
                               "AOLSPI no extrapolation", "AOLSPI Babel")]
    config_doc["reference"] = {"enabled": False}
    real = runner.run_one

    def crash_in_run_2(job, on_trial=None):
        if job.run == 2:
            raise RuntimeError("simulated crash in run 2")
        return real(job, on_trial=on_trial)

    monkeypatch.setattr(runner, "run_one", crash_in_run_2)
    with pytest.raises(StudyError, match="run 2|aolspi/2") as info:
        run_study("pendulum", config=config_doc, out=tmp_path, workers=1, progress=False, figures=False)
    assert len(info.value.failures) == 1
    stored = sorted(p.name for p in (tmp_path / "runs" / "aolspi").glob("run-*.json"))
    assert stored == ["run-1.json", "run-3.json"]
    for name in stored:
        assert len(json.loads((tmp_path / "runs" / "aolspi" / name).read_text())["rows"]) == 2
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["status"] == "incomplete" and "simulated crash" in manifest["failures"][0]["error"]
    assert not (tmp_path / "trials.csv").exists()
    monkeypatch.setattr(runner, "run_one", real)
    again = run_study("pendulum", config=config_doc, out=tmp_path, workers=1, progress=False, figures=False)
    assert (again.computed, again.reused) == (1, 2)


def test_dask_cluster_gives_the_same_numbers_as_local_processes(tmp_path):
    distributed = pytest.importorskip("distributed")
    config_doc = tiny(runs=2, trials=3)
    config_doc["variants"] = [{"label": v, "enabled": False} for v in ("OLSPI 11x11 grid", "AOLSPI Babel")]
    config_doc["reference"] = {"enabled": False}
    local = run_study("pendulum", config=config_doc, out=tmp_path / "local", workers=2, progress=False,
                      figures=False)
    # two threads per worker: runs share a process, each with its own plant instance
    with distributed.LocalCluster(n_workers=2, threads_per_worker=2, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        remote = run_study("pendulum", config=config_doc, out=tmp_path / "dask", scheduler=cluster.scheduler_address,
                           progress=False, figures=False)
    assert remote.computed == local.computed == 2 * len(local.config.variants)
    assert_same_numbers(rows_without_timing(tmp_path / "dask" / "trials.csv"),
                        rows_without_timing(tmp_path / "local" / "trials.csv"))
    manifest = json.loads((tmp_path / "dask" / "manifest.json").read_text())
    assert manifest["scheduler"] == cluster.scheduler_address


def test_fmpy_backend_gives_the_same_numbers_as_the_native_host(tmp_path):
    if runner.resolve_backend("pendulum_swingup", "native") != "native":
        pytest.skip("the native FMI host is not available")
    config_doc = tiny(runs=1, trials=2)
    config_doc["variants"] = [{"label": v, "enabled": False} for v in ("OLSPI 11x11 grid", "AOLSPI Babel")]
    config_doc["reference"] = {"enabled": False}
    native = run_study("pendulum", config=config_doc, out=tmp_path / "native", workers=1, progress=False,
                       figures=False, backend="native")
    fmpy = run_study("pendulum", config=config_doc, out=tmp_path / "fmpy", workers=1, progress=False,
                     figures=False, backend="fmpy")
    assert (native.backend, fmpy.backend) == ("native", "fmpy")
    assert_same_numbers(rows_without_timing(tmp_path / "native" / "trials.csv"),
                        rows_without_timing(tmp_path / "fmpy" / "trials.csv"))


def test_bad_scheduler_address_is_a_clear_error(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(parallel, "DASK_CONNECT_TIMEOUT", "1s")
    config_doc = tiny(runs=1, trials=1)
    config_doc["reference"] = {"enabled": False}
    with pytest.raises(ValueError, match="--scheduler"):
        run_study("pendulum", config=config_doc, out=tmp_path, scheduler="tcp://127.0.0.1:1", progress=False)


@pytest.mark.parametrize("name, figures", [
    ("car-on-hill", ["fig3_score"]),
    ("sparsification", ["fig2_sparsification"]),
    ("trust-radius", ["fig7_trust_radius"]),
    ("extrapolation", ["fig8_extrapolation"]),
])
@needs_matplotlib
@needs_pyarrow
def test_every_study_runs_tiny_and_draws_its_figures(tmp_path, name, figures):
    doc: Dict[str, Any] = {"study": {"runs": 1, "trials": 2}}
    if name == "sparsification":
        doc["variants"] = [{"label": "ALD", "sweep": {"count": 2}}, {"label": "coherence", "sweep": {"count": 2}}]
    elif name == "extrapolation":
        doc["study"] = {"runs": 1, "trials": 1, "steps_per_trial": 60}
    else:
        doc["study"]["steps_per_trial"] = 20
    result = run_study(name, config=doc, out=tmp_path, workers=1, progress=False)
    for fig in figures:
        assert (tmp_path / "figures" / f"{fig}.png").stat().st_size > 1000
        assert (tmp_path / "figures" / f"{fig}.pdf").stat().st_size > 1000
    assert result.summary and (tmp_path / "trials.parquet").is_file()
    if name == "extrapolation":
        ext = results.read_table(tmp_path / "extrapolation.csv", results.EXTRAPOLATION_COLUMNS)
        assert ext["entry"].size == 3 * ext["entry"].max() and np.all(np.isfinite(ext["A_est"]))
        assert "leave-one-out" in result.summary_text


def test_cli_study_prints_the_summary_and_rejects_bad_input(tmp_path, capsys):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text("[study]\nruns = 1\ntrials = 1\nsteps_per_trial = 10\n\n[reference]\nenabled = false\n\n"
                   "[[variants]]\nlabel = \"OLSPI 11x11 grid\"\nenabled = false\n\n"
                   "[[variants]]\nlabel = \"AOLSPI Babel\"\nenabled = false\n")
    out = tmp_path / "out"
    assert cli.main(["study", "pendulum", "--config", str(cfg), "--out", str(out), "--workers", "1",
                     "--no-progress", "--no-figures"]) == 0
    printed = capsys.readouterr().out
    assert "AOLSPI no extrapolation" in printed and str(out) in printed
    assert cli.main(["study", "pendulm"]) == 2
    assert "expected one of" in capsys.readouterr().err
    assert cli.main(["study", "pendulum", "--config", str(tmp_path / "nope.toml")]) == 2
    with pytest.raises(SystemExit) as info:
        cli.main(["study", "pendulum", "--runs", "0"])
    assert info.value.code == 2
    assert cli.main(["preset", "car-on-hill"]) == 0
    assert "[study]" in capsys.readouterr().out


def test_cli_refuses_bad_scheduler_and_unwritable_out(capsys):
    from lspi.studies import cli

    assert cli.main(["study", "extrapolation", "--scheduler", "notanaddress", "--no-progress"]) == 2
    assert "--scheduler" in capsys.readouterr().err
    assert cli.main(["study", "extrapolation", "--out", "/proc/lspi-cannot-write", "--no-progress", "-q"]) == 2
    assert "/proc/lspi-cannot-write" in capsys.readouterr().err


def _checkpointed_car_job(tmp_path, monkeypatch):
    """A 5-trial OKLSPI car run that checkpoints every 2 trials into tmp_path/checkpoints."""
    from lspi.studies import config as _config, runner

    monkeypatch.setattr(runner, "CHECKPOINT_EVERY", 2)
    cfg = _config.resolve("car-on-hill", None, runs=1, trials=5)
    variant = cfg.variants[0]
    return runner.RunJob(cfg.name, cfg.task, "native", variant, 1, cfg.seeds()[1], 5, cfg.steps_per_trial,
                         cfg.eval_every, cfg.clock, cfg.run_hash(variant, 1), cfg.analysis,
                         checkpoint_dir=str(tmp_path / "checkpoints"))


def _killed_at_trial_5(job) -> None:
    """Runs `job` and interrupts it after its 5th trial (its last checkpoint: trial 4)."""
    from lspi.studies import runner

    calls = []

    def kill() -> None:
        calls.append(1)
        if len(calls) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.run_one(job, on_trial=kill)


def test_a_killed_run_resumes_from_its_checkpoint_with_the_same_rows(tmp_path, monkeypatch):
    """Issue 11: a run killed after its checkpoint goes on from there, and its rows are those of
    the uninterrupted run (timings aside)."""
    from lspi.studies import runner

    job = _checkpointed_car_job(tmp_path, monkeypatch)
    whole = runner.run_one(job.__class__(**{**job.__dict__, "checkpoint_dir": None}))
    _killed_at_trial_5(job)
    resumed = runner.run_one(job)
    assert resumed["resumed_at_trial"] == 4 and whole["resumed_at_trial"] == 0
    strip = lambda rows: [{k: v for k, v in r.items() if k not in runner.TIMING_COLUMNS} for r in rows]  # noqa: E731
    assert strip(resumed["rows"]) == strip(whole["rows"])
    # The checkpoint stays until the caller stored the result (a killed parent loses nothing).
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["oklspi-run1.lspi", "oklspi-run1.rows.json"]
    runner.RunCheckpoint.remove_for(str(tmp_path / "checkpoints"), *job.key)
    assert not any((tmp_path / "checkpoints").iterdir())


def test_a_foreign_or_unusable_checkpoint_is_not_used(tmp_path, monkeypatch):
    """The review: an agent file of another run in checkpoints/ was resumed from; a directory in
    place of the checkpoint made every retry fail."""
    from lspi.studies import runner

    job = _checkpointed_car_job(tmp_path, monkeypatch)
    _killed_at_trial_5(job)
    other = lspi.Oklspi(**{**lspi.load(tmp_path / "checkpoints" / "oklspi-run1.lspi").config, "seed": 99})
    other.history = [{}] * 4
    other.save(tmp_path / "checkpoints" / "oklspi-run1.lspi")  # a foreign agent with the right history length
    assert runner.RunCheckpoint(job).load() is None
    runner.RunCheckpoint.remove_for(str(tmp_path / "checkpoints"), *job.key)
    (tmp_path / "checkpoints" / "oklspi-run1.lspi").mkdir()
    assert runner.run_one(job)["resumed_at_trial"] == 0  # ran without checkpoints, did not fail


def test_a_shared_action_range_does_not_reach_a_variant_with_its_own_discrete_actions():
    """An [agent] action_range meant for the continuous lines: the discrete OKLSPI line keeps its
    own actions (the review of issue 14: the whole config was refused once OKLSPI took intervals)."""
    cfg = config.resolve("pendulum", {"agent": {"action_range": [-2.0, 2.0]}})
    by_label = {v.label: v.params for v in cfg.variants}
    assert "action_range" not in by_label["OKLSPI"] and by_label["OKLSPI"]["actions"] == [-3.0, 0.0, 3.0]
    assert "actions" not in by_label["OKLSPI continuous actions"]
