"""The sparse agents (issue 13, ``system="sparse"``): with a compact kernel they learn the dense
agent's dictionary and theta (the paper's equations on dense storage) to 1e-8 on the pendulum, save
and load with their own records, and refuse what the sparse system cannot do, naming the argument."""

from __future__ import annotations

import os
import pickle

import numpy as np
import pytest

import lspi
from lspi import _core
from standins import PENDULUM_S0, pendulum_environment

from test_agent_file import read_records

SETTINGS = dict(action_range=(-3, 3), M=2, mu0=0.5, gamma=0.98, k_theta=5, seed=3, kernel="wendland",
                kernel_radius=2.5)


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def test_sparse_aolspi_learns_the_dense_agents_dictionary_and_theta_on_the_pendulum():
    env = pendulum_environment()
    dense = lspi.Aolspi([0.3, 40.0], **SETTINGS)
    sparse = lspi.Aolspi([0.3, 40.0], system="sparse", **SETTINGS)
    # The same plant and exploration draws: the same stream up to the greedy actions' rounding (the
    # two argmaxes see thetas equal to about 1e-13), so the dictionaries agree to rounding too.
    dense.learn(env, 8, 150)
    sparse.learn(env, 8, 150)
    assert sparse.dictionary_size == dense.dictionary_size > 20
    np.testing.assert_allclose(sparse.dictionary, dense.dictionary, rtol=1e-9, atol=1e-12)
    assert relative(sparse.theta, dense.theta) < 1e-8
    assert relative(sparse.A, dense.A) < 1e-8
    assert sparse._agent.blocks < sparse.dictionary_size ** 2 / 2  # only pairs active together
    for state in PENDULUM_S0[:5]:
        assert sparse.greedy(state) == pytest.approx(dense.greedy(state), abs=1e-6)
    assert sparse.evaluate(env, PENDULUM_S0[:4], 50) == pytest.approx(dense.evaluate(env, PENDULUM_S0[:4], 50),
                                                                      rel=1e-9)


def test_sparse_oklspi_learns_the_dense_agents_theta():
    env = pendulum_environment()
    settings = dict(actions=[-3.0, 0.0, 3.0], mu0=0.5, gamma=0.98, seed=2, kernel="tapered", kernel_radius=2.5)
    dense = lspi.Oklspi([0.3, 40.0, 2.0], **settings)
    sparse = lspi.Oklspi([0.3, 40.0, 2.0], system="sparse", **settings)
    dense.learn(env, 5, 150)
    sparse.learn(env, 5, 150)
    assert sparse.dictionary_size == dense.dictionary_size > 20
    assert relative(sparse.theta, dense.theta) < 1e-8


def test_sparse_agent_saves_loads_and_pickles_and_continues_exactly(tmp_path):
    env = pendulum_environment()
    agent = lspi.Aolspi(state_box=([-np.pi, -15 * np.pi], [np.pi, 15 * np.pi]), width=0.1, action_range=(-3, 3), M=2,
                        system="sparse", kernel="wendland", kernel_radius=2.5, seed=1)
    agent.learn(env, 2, 100)
    path = tmp_path / "sparse.lspi"
    agent.save(path)
    records = read_records(path.read_bytes())["records"]
    assert records["system.kind"] == "sparse" and "A" not in records and "A.blocks" in records
    loaded = lspi.load(path)
    assert loaded.config["system"] == "sparse" and loaded._agent.system_kind == "sparse"
    copied = pickle.loads(pickle.dumps(agent))
    core, _ = _core.load_agent(str(path))  # the C++ reader alone
    assert type(core).__name__ == "SparseAolspi"
    for other in (loaded, copied):
        np.testing.assert_array_equal(other.theta, agent.theta)
    agent.learn(env, 1, 100)
    for other in (loaded, copied):
        other.learn(env, 1, 100)
        np.testing.assert_array_equal(other.theta, agent.theta)
        np.testing.assert_array_equal(other.A, agent.A)
    action, _ = loaded.predict(np.array([0.3, -1.0]), deterministic=True)
    assert action == agent.predict(np.array([0.3, -1.0]), deterministic=True)[0]
    # Checkpoints go through the same file: the last one is the agent after the run.
    agent.learn(env, 2, 50, checkpoint=tmp_path / "checkpoint.lspi")
    np.testing.assert_array_equal(lspi.load(tmp_path / "checkpoint.lspi").theta, agent.theta)


def test_dense_files_and_configs_have_no_system_record(tmp_path):
    agent = lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, kernel="wendland")
    agent.save(tmp_path / "dense.lspi")
    assert "system.kind" not in read_records((tmp_path / "dense.lspi").read_bytes())["records"]
    assert "system" not in agent.config and agent._agent.system_kind == "dense"


@pytest.mark.parametrize("kwargs, argument", [
    (dict(system="sparse"), "kernel"),  # the Gaussian (34): no compact support
    (dict(system="sparse", kernel="wendland", sparsification="ald", mu0=0.1), "sparsification"),
    (dict(system="banded", kernel="wendland"), "system"),
    (dict(system="sparse", kernel="wendland", solver="sherman-morrison"), "solver"),
    (dict(system="sparse", kernel="wendland", A_start="zero"), "A_start"),
    (dict(system="sparse", kernel="wendland", kernel_radius=0.0), "kernel_radius"),
])
def test_bad_sparse_settings_are_refused_naming_the_argument(kwargs, argument):
    with pytest.raises(ValueError, match=f"^(invalid )?{argument}\\b"):
        lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, **kwargs)


def test_a_system_that_is_not_a_string_is_a_type_error():
    with pytest.raises(TypeError, match="^system"):
        lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, kernel="wendland", system=3)


def test_the_dense_system_views_of_a_sparse_agent_are_refused():
    agent = lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, kernel="wendland", system="sparse")
    agent.update([0.1, 0.0], 1.0, -1.0, [0.1, 0.1], False)
    with pytest.raises(ValueError, match="^invalid A_inverse"):
        agent.A_inverse
    with pytest.raises(ValueError, match="^invalid A\\b"):
        agent._agent.restore_system(np.eye(3), np.zeros(3), np.zeros(3), 1)
    assert agent.A.shape == (3, 3) and agent.feature_count == 3


def test_from_env_builds_a_sparse_agent_for_the_4d_cart_pole_that_learns_the_dense_one():
    from lspi import tasks

    env = tasks.make_environment("cart_pole_balance")
    settings = dict(width=0.3, kernel="wendland", kernel_radius=3.0, seed=1, solver="direct")
    dense = lspi.Aolspi.from_env(env, **settings)
    sparse = lspi.Aolspi.from_env(env, system="sparse", **settings)
    assert sparse.config["system"] == "sparse" and sparse.state_dim == 4
    dense.learn(env, 3, 40)
    sparse.learn(env, 3, 40)
    assert sparse.dictionary_size == dense.dictionary_size > 5
    assert relative(sparse.theta, dense.theta) < 1e-8


def test_the_iterative_theta_options_report_their_residual_and_are_saved(tmp_path):
    env = pendulum_environment()
    common = dict(SETTINGS, system="sparse")
    bicgstab = lspi.Aolspi([0.3, 40.0], theta_solver="bicgstab", theta_tolerance=1e-10, theta_max_iterations=400,
                           **common)
    bicgstab.learn(env, 3, 150)
    report = bicgstab.theta_report
    assert report["solves"] == 3 * 150 // 5 and report["failures"] == 0
    a, b, theta = bicgstab.A, bicgstab.b, bicgstab.theta
    assert np.linalg.norm(b - a @ theta) / np.linalg.norm(b) <= 1e-9  # what it reports, checked afresh
    ilstd = lspi.Aolspi([0.3, 40.0], theta_solver="ilstd", ilstd_updates=4, **common)
    ilstd.learn(env, 3, 150)
    a, b, theta = ilstd.A, ilstd.b, ilstd.theta
    assert ilstd.theta_report["last_residual"] == pytest.approx(np.linalg.norm(b - a @ theta) / np.linalg.norm(b),
                                                                rel=1e-6)
    ilstd.save(tmp_path / "ilstd.lspi")
    records = read_records((tmp_path / "ilstd.lspi").read_bytes())["records"]
    assert records["system.theta_solver"] == "ilstd" and records["system.ilstd_updates"] == 4
    loaded = lspi.load(tmp_path / "ilstd.lspi")
    assert loaded.config["theta_solver"] == "ilstd" and loaded._agent.theta_options.updates == 4
    np.testing.assert_array_equal(loaded.theta, ilstd.theta)
    with pytest.raises(ValueError, match="^theta_solver"):
        lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, kernel="wendland", theta_solver="ilstd")
    with pytest.raises(ValueError, match="^(invalid )?theta_tolerance"):
        lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2, kernel="wendland", system="sparse",
                    theta_solver="bicgstab", theta_tolerance=2.0)
    with pytest.raises(ValueError, match="^theta_report"):
        lspi.Aolspi([0.3, 40.0], action_range=(-3, 3), M=2).theta_report


def test_the_documented_sparse_pendulum_study_config_resolves_to_its_three_variants():
    import pathlib

    from lspi.studies import config

    path = pathlib.Path(__file__).resolve().parents[2] / "docs" / "sparse_pendulum.toml"
    cfg = config.resolve("pendulum", path)
    variants = {v.label: v for v in cfg.variants}
    assert sorted(variants) == ["AOLSPI", "AOLSPI Wendland, dense system", "AOLSPI Wendland, sparse system"]
    sparse = variants["AOLSPI Wendland, sparse system"].params
    assert sparse["system"] == "sparse" and sparse["kernel"] == "wendland" and sparse["solver"] == "direct"
    with pytest.raises(ValueError, match="system"):
        config.resolve("pendulum", {"variants": [{"label": "AOLSPI", "system": "banded"}]})


def test_a_refused_growth_changes_nothing_and_the_agent_still_saves(tmp_path):
    """Review of issue 13: a state whose scaled coordinate overflows is refused before the system,
    the rule and the dictionary grow (it used to grow them, then refuse, leaving an unloadable agent)."""
    agent = lspi.Aolspi([0.3, 40.0], system="sparse", **SETTINGS)
    for i in range(5):
        agent.update([0.1 * i, 0.0], 1.0, -1.0, [0.1 * i + 0.05, 0.0], False)
    before = (agent.dictionary_size, agent._agent.feature_count, agent.steps, agent.theta.copy())
    for _ in range(2):
        with pytest.raises(ValueError, match="point"):
            agent.update([1.7e308, 0.0], 1.0, -1.0, [0.0, 0.0], False)
    assert (agent.dictionary_size, agent._agent.feature_count, agent.steps) == before[:3]
    np.testing.assert_array_equal(agent.theta, before[3])
    agent.save(tmp_path / "a.lspi")
    back = lspi.load(tmp_path / "a.lspi")
    assert back.dictionary_size == agent.dictionary_size
    pickle.loads(pickle.dumps(agent))


@pytest.mark.parametrize("system", ["dense", "sparse"])
def test_theta_arguments_are_checked_whatever_the_solver(system):
    base = dict(SETTINGS, system=system)
    for bad in ({"theta_tolerance": "abc"}, {"theta_tolerance": float("nan")}, {"theta_tolerance": 1e-160},
                {"theta_max_iterations": -7}, {"theta_max_iterations": 10**6}, {"ilstd_updates": None},
                {"ilstd_updates": 2**31 - 1}):
        name = next(iter(bad))
        with pytest.raises((ValueError, TypeError), match=name):
            lspi.Aolspi([0.3, 40.0], **base, **bad)


def test_ilstd_does_not_stall_on_the_coordinate_it_just_updated():
    """Review of issue 13: after a line-minimising step along e_j, (A e_j)^T mu = 0, so choosing j
    again stepped 0 for ever and the residual stayed at 0.039 whatever the number of updates. Now
    more updates give a smaller residual ||b - A theta|| / ||b||, computed afresh here."""
    env = pendulum_environment()
    residuals = []
    for updates in (2, 200, 2000):
        agent = lspi.Aolspi([0.3, 40.0], system="sparse", theta_solver="ilstd", ilstd_updates=updates, **SETTINGS)
        agent.learn(env, 2, 100)
        core = agent._agent
        a, b = np.asarray(core.A), np.asarray(core.b)
        fresh = float(np.linalg.norm(b - a @ agent.theta) / np.linalg.norm(b))
        assert fresh == pytest.approx(agent.theta_report["last_residual"], rel=1e-6)
        residuals.append(fresh)
    assert residuals[0] > residuals[1] > residuals[2]


def test_the_exact_solve_reports_its_solves_and_the_residual_of_the_theta_it_found():
    env = pendulum_environment()
    agent = lspi.Aolspi([0.3, 40.0], system="sparse", **SETTINGS)
    agent.learn(env, 2, 100)
    report = agent.theta_report
    # One exact solve every k_theta = 5 updates; the residual is computed here from A, b, theta.
    assert report["solves"] == agent._agent.steps // 5
    assert report["failures"] == agent._agent.failed_solves == 0
    residual = np.linalg.norm(agent.b - agent.A @ agent.theta) / np.linalg.norm(agent.b)
    assert residual < 1e-9
    assert report["last_residual"] == pytest.approx(residual, rel=1e-3, abs=1e-14)


def test_sparse_reserve_makes_room_for_blocks_and_refuses_what_cannot_fit():
    env = pendulum_environment()
    agent = lspi.Aolspi([0.3, 40.0], system="sparse", **SETTINGS)
    agent.learn(env, 2, 100)
    blocks_per_entry = agent._agent.blocks / agent.dictionary_size
    agent.reserve(4 * agent.dictionary_size)  # the default: blocks per entry so far
    agent.reserve(100, blocks=5000)
    with pytest.raises(ValueError, match="blocks: only for system='sparse'"):
        lspi.Aolspi([0.3, 40.0], **SETTINGS).reserve(10, blocks=10)
    with pytest.raises(ValueError, match="blocks: expected a non-negative"):
        agent.reserve(10, blocks=-1)
    before = (agent.dictionary_size, agent._agent.blocks, agent.theta.copy())
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    # The agent's workspace alone (about 250 bytes an entry at P = 3) beyond the machine's memory.
    with pytest.raises(ValueError, match="entries: .*workspace, points and index"):
        agent.reserve(memory // 200, blocks=0)
    # Each part fits (entries ~0.4, blocks ~0.8 of the memory), their sum does not.
    with pytest.raises(ValueError, match=f"blocks: .*{memory // 200} blocks of A, with the agent's workspace"):
        agent.reserve(memory // 1000, blocks=memory // 200)
    assert (agent.dictionary_size, agent._agent.blocks) == before[:2]
    np.testing.assert_array_equal(agent.theta, before[2])
    agent.learn(env, 1, 50)  # and it goes on learning
    assert agent._agent.blocks / agent.dictionary_size >= 1.0 and blocks_per_entry >= 1.0


@pytest.mark.parametrize("system", ["dense", "sparse"])
def test_a_refused_restore_leaves_the_agent_as_it_was(system):
    # A rollback or load whose system is refused after the dictionary was set must not leave the
    # new dictionary with a fresh system: the whole previous state comes back.
    env = pendulum_environment()
    source = lspi.Aolspi([0.3, 40.0], system=system, **{**SETTINGS, "seed": 1})
    target = lspi.Aolspi([0.3, 40.0], system=system, **{**SETTINGS, "seed": 2})
    source.learn(env, 2, 100)
    target.learn(env, 1, 60)
    arrays = {k: np.array(v) for k, v in source._arrays().items()}
    arrays["theta"][0] = np.nan
    before = {k: np.array(v) for k, v in target._arrays().items()}
    assert target.dictionary_size != source.dictionary_size
    with pytest.raises(ValueError, match="theta"):
        target._restore_arrays(arrays)
    after = target._arrays()
    assert set(after) == set(before)
    for key in before:
        np.testing.assert_array_equal(after[key], before[key], err_msg=key)


def test_a_refused_restore_of_an_ilstd_agent_goes_on_learning_bit_for_bit():
    # A NaN is seen in the arrays before anything changes: iLSTD's residual is not recomputed.
    env = pendulum_environment()
    twins = [lspi.Aolspi([0.3, 40.0], system="sparse", theta_solver="ilstd", **SETTINGS) for _ in range(2)]
    for agent in twins:
        agent.learn(env, 1, 60)
    bad = {k: np.array(v) for k, v in twins[0]._arrays().items()}
    bad["b"][3] = np.nan
    with pytest.raises(ValueError, match="b: expected finite"):
        twins[0]._restore_arrays(bad)
    for agent in twins:
        agent.learn(env, 1, 60)
    np.testing.assert_array_equal(twins[0].theta, twins[1].theta)


@pytest.mark.parametrize("solver", ["ilstd", "exact"])
def test_the_reported_residual_is_finite_for_huge_finite_rewards(solver):
    # Rewards of -1e300 keep theta and b finite, but ||b||^2 overflows: the relative residual was a
    # silent NaN (inf / inf) before it was computed with stableNorm (found in review).
    agent = lspi.Aolspi([0.5] * 3, action_range=(-1, 1), M=2, kernel="wendland", kernel_radius=3.0, system="sparse",
                        mu0=0.5, theta_solver=solver, k_theta=3, seed=4)
    rng = np.random.default_rng(7)
    s = rng.uniform(-1, 1, 3)
    for _ in range(120):
        s2 = np.clip(s + rng.normal(0, 0.08, 3), -1, 1)
        agent.update(s, rng.uniform(-1, 1), -1e300, s2, False)
        s = s2
    assert np.all(np.isfinite(agent.b)) and np.all(np.isfinite(agent.theta))
    residual = agent.theta_report["last_residual"]
    a, b, theta = agent.A, agent.b, agent.theta
    scale = np.abs(b).max()  # the same ratio computed afresh, scaled so that nothing overflows
    assert np.isfinite(residual) and residual == pytest.approx(
        np.linalg.norm((b - a @ theta) / scale) / np.linalg.norm(b / scale), rel=1e-6, abs=1e-12)
