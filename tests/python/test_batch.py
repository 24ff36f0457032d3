"""The batch baselines (lspi.Lspi, lspi.Klspi) and their data (lspi.TransitionDataset): the same
theta as the NumPy oracle (tests/oracle/batch_oracle.py) at every iteration, terminal handling,
selection, files and bad input."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import lspi
from lspi import tasks
from oracle import batch_oracle, lspi_oracle

# theta agrees with the oracle to this, relative to the largest |theta| (at least 1): both solve the
# same well-posed system, in a different summation order.
TOL = 1e-10


def point_mass(n, seed=0, actions=(-1.0, 1.0), continuous=False):
    """Random transitions of x' = x + 0.1 v, v' = v + 0.1 u, r = -(x'^2 + 0.1 v'^2); terminal when
    |x'| > 1 (both kinds occur)."""
    rng = np.random.default_rng(seed)
    s = rng.uniform(-1, 1, (n, 2))
    a = rng.uniform(-1, 1, n) if continuous else rng.choice(actions, n)
    s2 = np.column_stack([s[:, 0] + 0.1 * s[:, 1], s[:, 1] + 0.1 * a])
    r = -(s2[:, 0] ** 2 + 0.1 * s2[:, 1] ** 2)
    return lspi.TransitionDataset(s, a, r, s2, np.abs(s2[:, 0]) > 1.0)


def oracle_run(oracle, data):
    return oracle.learn(data.states, data.actions, data.rewards, data.next_states, data.terminals)


def assert_same_iterates(agent, expected, changes, converged):
    assert agent.iterations == len(expected)
    for k, (actual, want) in enumerate(zip(agent.iterates, expected)):
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.max(np.abs(actual - want)) <= TOL * scale, f"iterate {k + 1}"
    assert [h["changes"] for h in agent.history] == changes
    assert agent.converged == converged


def test_lspi_discrete_matches_the_oracle_at_every_iteration():
    data = point_mass(150, seed=1)
    centers = lspi_oracle.rbf_grid([-1, -1], [1, 1], [4, 4])
    agent = lspi.Lspi([0.2, 0.2], centers=centers, actions=[-1.0, 1.0], gamma=0.95, beta=1e-3,
                      max_iterations=8).learn(data)
    oracle = batch_oracle.OracleBatchLspi(centers, [0.2, 0.2], lspi_oracle.DiscreteActions([-1, 1]), 0.95, 1e-3,
                                          max_iterations=8)
    iterates, changes, converged = oracle_run(oracle, data)
    assert len(iterates) >= 2
    assert_same_iterates(agent, iterates, changes, converged)


def test_lspi_chebyshev_matches_the_oracle_at_every_iteration():
    data = point_mass(200, seed=2, continuous=True)
    centers = lspi_oracle.rbf_grid([-1, -1], [1, 1], [3, 3])
    agent = lspi.Lspi([0.3, 0.3], centers=centers, action_range=(-1.0, 1.0), M=2, gamma=0.9, beta=1e-2,
                      max_iterations=6, policy_tolerance=1e-9).learn(data)
    oracle = batch_oracle.OracleBatchLspi(centers, [0.3, 0.3], lspi_oracle.ChebyshevActions(-1, 1, 2), 0.9, 1e-2,
                                          max_iterations=6, tolerance=1e-9)
    iterates, changes, converged = oracle_run(oracle, data)
    assert_same_iterates(agent, iterates, changes, converged)


def test_klspi_matches_the_oracle_dictionary_and_iterates():
    data = point_mass(120, seed=3)
    sigma = [0.1, 0.1, 0.5]
    agent = lspi.Klspi(sigma, actions=[-1.0, 1.0], delta0=0.2, gamma=0.95, beta=1e-3, max_iterations=8).learn(data)
    oracle = batch_oracle.OracleBatchKlspi(sigma, lspi_oracle.DiscreteActions([-1, 1]), 0.2, 0.95, 1e-3,
                                           max_iterations=8)
    iterates, changes, converged = oracle_run(oracle, data)
    np.testing.assert_array_equal(agent.dictionary, oracle.dictionary)
    assert 5 < len(oracle.dictionary) < 120
    assert_same_iterates(agent, iterates, changes, converged)


def test_terminal_transitions_do_not_bootstrap():
    # All terminal: A = beta I + Phi^T Phi whatever gamma, so theta does not depend on it, and
    # equals the regularised least-squares fit of the rewards.
    base = point_mass(100, seed=4)
    data = lspi.TransitionDataset(base.states, base.actions, base.rewards, base.next_states, np.ones(100, bool))
    centers = lspi_oracle.rbf_grid([-1, -1], [1, 1], [3, 3])
    thetas = [lspi.Lspi([0.3, 0.3], centers=centers, actions=[-1.0, 1.0], gamma=g, beta=0.1).learn(data).theta
              for g in (0.0, 0.5, 0.99)]
    oracle = batch_oracle.OracleBatchLspi(centers, [0.3, 0.3], lspi_oracle.DiscreteActions([-1, 1]), 0.5, 0.1)
    Phi = np.array([oracle.features(s, a) for s, a in zip(data.states, data.actions)])
    expected = np.linalg.solve(0.1 * np.eye(Phi.shape[1]) + Phi.T @ Phi, Phi.T @ data.rewards)
    for theta in thetas:
        np.testing.assert_allclose(theta, expected, rtol=1e-10, atol=1e-12)


def test_selection_keeps_the_best_iterate():
    data = point_mass(300, seed=5)
    train, held = data.split(0.7, seed=1)
    centers = lspi_oracle.rbf_grid([-1, -1], [1, 1], [4, 4])
    agent = lspi.Lspi([0.2, 0.2], centers=centers, actions=[-1.0, 1.0], gamma=0.95).learn(train, held_out=held)
    errors = [h["bellman_error"] for h in agent.history]
    assert agent.selected == int(np.argmin(errors)) + 1
    np.testing.assert_array_equal(agent.theta, agent.iterates[agent.selected - 1])
    # The held-out error is the mean squared TD error under that iterate (the oracle's features).
    oracle = batch_oracle.OracleBatchLspi(centers, [0.2, 0.2], lspi_oracle.DiscreteActions([-1, 1]), 0.95, 1e-3)
    theta = agent.iterates[0]
    q = np.array([oracle.features(s, a) @ theta for s, a in zip(held.states, held.actions)])
    q2 = np.array([0.0 if t else oracle.features(s2, oracle.greedy(s2, theta)) @ theta
                   for s2, t in zip(held.next_states, held.terminals)])
    np.testing.assert_allclose(errors[0], np.mean((held.rewards + 0.95 * q2 - q) ** 2), rtol=1e-10)


def test_validation_selection_on_the_car():
    env = tasks.make_environment("car_on_hill")
    data = lspi.TransitionDataset.collect(env, 600, steps_per_episode=20, seed=3)
    starts = np.array([[-0.3, 0.0], [0.2, 0.5]])
    agent = lspi.Lspi([0.1, 0.5], grid=([-1, -3], [1, 3], [5, 5]), actions=[-4.0, 4.0], gamma=0.97,
                      max_iterations=4)
    agent.learn(data, validation=lspi.Validation(env, starts, 30, discount=0.97))
    scores = [h["validation"] for h in agent.history]
    assert agent.selected == int(np.argmax(scores)) + 1
    # the handed-over policy is the selected iterate (ties in the scores cannot hide another one)
    np.testing.assert_array_equal(agent.theta, agent.iterates[agent.selected - 1])
    assert agent.evaluate(env, starts, 30, 0.97) == pytest.approx(max(scores), abs=1e-12)
    assert np.isfinite(tasks.score(agent, env))


def test_collect_logs_consistent_episodes():
    env = tasks.make_environment("car_on_hill")
    data = lspi.TransitionDataset.collect(env, 300, steps_per_episode=25, seed=1)
    assert len(data) == 300 and data.state_dim == 2
    assert set(np.unique(data.actions)) <= {-4.0, 4.0}
    # the car's reward is nonzero exactly at its terminal states (Ernst et al.)
    np.testing.assert_array_equal(data.rewards != 0, data.terminals)
    # inside an episode, each transition starts where the last one ended
    same = np.all(data.next_states[:-1] == data.states[1:], axis=1)
    ends = np.flatnonzero(~same)
    assert np.all(np.diff(np.concatenate([[-1], ends])) <= 25)
    constant = lspi.TransitionDataset.collect(env, 50, lambda s: 4.0, steps_per_episode=10, seed=2)
    assert np.all(constant.actions == 4.0)
    # an agent's epsilon-greedy behaviour with epsilon = 0 is its greedy policy
    agent = lspi.Lspi([0.1, 0.5], grid=([-1, -3], [1, 3], [3, 3]), actions=[-4.0, 4.0], gamma=0.97).learn(data)
    greedy = lspi.TransitionDataset.collect(env, 40, agent, epsilon=0.0, seed=4)
    assert all(a == agent.greedy(s) for s, a in zip(greedy.states, greedy.actions))


@pytest.mark.parametrize("suffix", [".parquet", ".npz"])
def test_dataset_files_round_trip_and_concatenate(tmp_path, suffix):
    data = point_mass(40, seed=6)
    path = tmp_path / f"data{suffix}"
    data.save(path)
    back = lspi.TransitionDataset.load(path)
    for name in ("states", "actions", "rewards", "next_states", "terminals"):
        np.testing.assert_array_equal(getattr(back, name), getattr(data, name))
    both = lspi.TransitionDataset.concatenate([data, back[:10]])
    assert len(both) == 50
    np.testing.assert_array_equal(both.states[40:], data.states[:10])
    with pytest.raises(ValueError, match="path"):
        lspi.TransitionDataset.load(tmp_path / "missing.csv")


def test_dataset_refuses_bad_input():
    s = np.zeros((3, 2))
    v = np.zeros(3)
    with pytest.raises(ValueError, match="states"):
        lspi.TransitionDataset(np.zeros((0, 2)), [], [], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="actions"):
        lspi.TransitionDataset(s, np.zeros(2), v, s)
    with pytest.raises(ValueError, match="next_states"):
        lspi.TransitionDataset(s, v, v, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="rewards"):
        lspi.TransitionDataset(s, v, [0.0, np.nan, 0.0], s)
    with pytest.raises(ValueError, match="terminals"):
        lspi.TransitionDataset(s, v, v, s, [0, 2, 1])
    with pytest.raises(ValueError, match="datasets"):
        lspi.TransitionDataset.concatenate([lspi.TransitionDataset(s, v, v, s),
                                            lspi.TransitionDataset(np.zeros((2, 1)), [0, 0], [0, 0], np.zeros((2, 1)))])


def test_learners_refuse_bad_data_and_settings():
    centers = lspi_oracle.rbf_grid([-1, -1], [1, 1], [2, 2])
    agent = lspi.Lspi([0.2, 0.2], centers=centers, actions=[-1.0, 1.0])
    with pytest.raises(ValueError, match="data.actions"):
        agent.learn(point_mass(20, actions=(-1.0, 0.5)))
    with pytest.raises(ValueError, match="data"):
        agent.learn(lspi.TransitionDataset(np.zeros((2, 1)), [1, 1], [0, 0], np.zeros((2, 1))))
    with pytest.raises(ValueError, match="not trained"):
        agent.greedy([0.0, 0.0])
    with pytest.raises(ValueError, match="beta"):
        lspi.Lspi([0.2, 0.2], centers=centers, actions=[-1.0, 1.0], beta=0.0)
    with pytest.raises(ValueError, match="max_iterations"):
        lspi.Klspi([0.2, 0.2, 0.2], actions=[-1.0, 1.0], max_iterations=0)
    with pytest.raises(ValueError, match="delta0"):
        lspi.Klspi([0.2, 0.2, 0.2], actions=[-1.0, 1.0], delta0=0.0)


@pytest.mark.parametrize("kind", ["Lspi", "Klspi"])
def test_trained_policy_saves_and_loads(tmp_path, kind):
    data = point_mass(200, seed=7)
    if kind == "Lspi":
        agent = lspi.Lspi([0.2, 0.2], grid=([-1, -1], [1, 1], [3, 3]), actions=[-1.0, 1.0], gamma=0.9).learn(data)
    else:
        agent = lspi.Klspi([0.1, 0.1, 0.5], actions=[-1.0, 1.0], delta0=0.3, gamma=0.9).learn(data)
    path = tmp_path / "policy.lspi"
    agent.save(path)
    back = lspi.load(path)
    assert type(back) is type(agent)
    assert back.history == agent.history and back.selected == agent.selected
    np.testing.assert_array_equal(back.theta, agent.theta)
    states = np.random.default_rng(0).uniform(-1, 1, (30, 2))
    np.testing.assert_array_equal(back.predict(states)[0], agent.predict(states)[0])
    # the file is the online agent of the same features: C++ reads it as that
    core, texts = lspi._core.load_agent(str(path))
    assert core.name == ("olspi" if kind == "Lspi" else "oklspi") and texts["python.class"] == kind
    if kind == "Klspi":  # the dictionary comes back with the policy
        np.testing.assert_array_equal(back.dictionary, agent.dictionary)
        assert back.dictionary.shape[0] == back.feature_count > 0

    def tampered(config=None, batch=None):
        extra = {k: v for k, v in texts.items() if k.startswith("python.")}
        if config is not None:
            extra["python.config"] = json.dumps({**json.loads(texts["python.config"]), **config})
        if batch is not None:
            extra["python.batch"] = json.dumps(batch)
        target = tmp_path / "tampered.lspi"
        lspi._core.save_agent(core, str(target), extra)
        return target

    # python.batch and python.config are checked before anything of their size is built
    for batch in ({"history": "abc", "selected": 1}, {"history": [], "selected": 1},
                  {"history": agent.history, "selected": 99}, {"history": agent.history, "selected": -3}):
        with pytest.raises(ValueError, match="python.batch"):
            lspi.load(tampered(batch=batch))
    if kind == "Lspi":
        with pytest.raises(ValueError, match="grid"):  # a grid instead of the stored centres
            lspi.load(tampered(config={"grid": [[-1, -1], [1, 1], [20000, 20000]]}))
        with pytest.raises(ValueError, match="centers"):
            lspi.load(tampered(config={"centers": [[0.0, 0.0]]}))
    else:
        with pytest.raises(ValueError, match="max_dictionary"):
            lspi.load(tampered(config={"max_dictionary": 1}))


def test_batch_study_runs_every_learner_on_the_same_data(tmp_path):
    from lspi.studies.batch import run_batch

    result = run_batch(sizes=(300,), runs=1, out=str(tmp_path / "batch"), plants=("car",), max_iterations=3,
                       progress=False)
    rows = result["rows"]
    assert [r["agent"] for r in rows] == ["LSPI", "LSPI + selection", "KLSPI", "KLSPI + selection",
                                          "LSPI + basis selection", "OKLSPI online"]
    for r in rows[:5]:
        assert 1 <= r["iterations"] <= 3 and 1 <= r["selected"] <= r["iterations"]
        assert -1.0 <= r["score"] <= 1.0  # (35): a discounted return of one terminal reward at most
    assert rows[0]["selected"] == rows[0]["iterations"]  # without selection: the last iterate
    assert (tmp_path / "batch" / "results.json").exists()
    assert "LSPI + selection" in result["summary_text"]


def test_batch_study_stores_each_run_and_resumes(tmp_path, monkeypatch):
    """Issue 16.1: a run's rows are on disk as soon as it ends; the same command keeps them."""
    import json

    from lspi.studies import batch as study

    calls = []
    interrupt_at = [3]

    def fake(plant, n, run, seed, max_iterations):
        calls.append((plant, n, run))
        if len(calls) == interrupt_at[0]:
            raise KeyboardInterrupt  # the study is stopped during its third run
        return [{"plant": plant, "n": n, "run": run, "agent": a, "score": 0.5, "seconds": 1.0, "iterations": 1,
                 "selected": 1, "converged": True, "features": 3}
                for a in ("LSPI", "LSPI + selection", "KLSPI", "KLSPI + selection", "LSPI + basis selection",
                          "OKLSPI online")]

    monkeypatch.setattr(study, "_one", fake)
    out = str(tmp_path / "b")
    with pytest.raises(KeyboardInterrupt):
        study.run_batch(sizes=(10, 20), runs=2, out=out, plants=("car",), progress=False)
    stored = json.loads((tmp_path / "b" / "results.json").read_text())
    assert {(r["n"], r["run"]) for r in stored["rows"]} == {(10, 0), (10, 1)} and len(stored["rows"]) == 12
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]
    calls.clear()
    interrupt_at[0] = 0  # no interruption from here on
    result = study.run_batch(sizes=(10, 20), runs=2, out=out, plants=("car",), progress=False)
    assert calls == [("car", 20, 0), ("car", 20, 1)]  # the two stored runs are not run again
    assert len(result["rows"]) == 24
    # another seed is another configuration: nothing is kept
    calls.clear()
    study.run_batch(sizes=(10,), runs=1, seed=7, out=out, plants=("car",), progress=False)
    assert calls == [("car", 10, 0)]


class _LearnsOnReset:
    """A validation environment whose reset runs another learn on the same learner (stands for a
    second caller between two validations of the first learn)."""

    def __init__(self, agent, data):
        import gymnasium as gym

        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (2,))
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,))
        self.agent, self.data, self.refused = agent, data, None

    def reset(self, seed=None, options=None):
        try:
            self.agent.learn(self.data)
        except ValueError as e:
            self.refused = str(e)
        return np.zeros(2), {}

    def step(self, action):
        return np.zeros(2), 0.0, True, False, {}


def test_learn_holds_the_learner_for_the_whole_call():
    """Issue 16.2: a learn from inside another (or another thread) is refused, so the policy is
    always an iterate of the data it was learnt from."""
    a, b = point_mass(200, seed=1), point_mass(200, seed=2)
    agent = lspi.Lspi([0.2, 0.2], centers=lspi_oracle.rbf_grid([-1, -1], [1, 1], [3, 3]), actions=[-1.0, 1.0],
                      gamma=0.95, max_iterations=3)
    env = _LearnsOnReset(agent, b)
    agent.learn(a, validation=lspi.Validation(env, np.zeros((1, 2)), 3))
    assert env.refused is not None and "learn() refused" in env.refused
    reference = lspi.Lspi([0.2, 0.2], centers=lspi_oracle.rbf_grid([-1, -1], [1, 1], [3, 3]), actions=[-1.0, 1.0],
                          gamma=0.95, max_iterations=3).learn(a)
    assert len(agent.iterates) == len(reference.iterates)
    for mine, theirs in zip(agent.iterates, reference.iterates):
        np.testing.assert_array_equal(mine, theirs)
    np.testing.assert_array_equal(agent.theta, reference.iterates[agent.selected - 1])


def test_bad_validation_is_refused_before_learning_and_changes_nothing():
    """Issue 16.4: a validation that cannot be used fails before the policy iteration; the learner
    keeps its last complete result."""
    env = tasks.make_environment("car_on_hill")
    agent = lspi.Lspi([0.1, 0.5], grid=([-1, -3], [1, 3], [3, 3]), actions=[-4.0, 4.0], max_iterations=3)
    agent.learn(point_mass(200, seed=1, actions=(-4.0, 4.0)))
    before = ([t.copy() for t in agent.iterates], agent.theta.copy(), list(agent.history), agent.selected)
    other = point_mass(200, seed=2, actions=(-4.0, 4.0))
    bad = [(lspi.Validation(env, np.zeros((2, 3)), 5), "validation.states"),
           (lspi.Validation(env, np.full((2, 2), np.nan), 5), "validation.states"),
           (lspi.Validation(env, np.zeros((2, 2)), 5, patience=2), "validation.patience"),
           (lspi.Validation(env, np.zeros((2, 2)), 5, min_delta=0.1), "validation.min_delta"),
           (lspi.Validation(env, np.zeros((2, 2)), 5, restore_best=False), "validation.restore_best"),
           ((env, np.zeros((2, 2)), 5), "validation")]
    for validation, name in bad:
        with pytest.raises(ValueError, match=name):
            agent.learn(other, validation=validation)
        assert [np.array_equal(x, y) for x, y in zip(agent.iterates, before[0])] == [True] * len(before[0])
        np.testing.assert_array_equal(agent.theta, before[1])
        assert agent.history == before[2] and agent.selected == before[3]


def test_a_non_finite_first_solve_is_refused_naming_the_rewards():
    """Issue 16.5: rewards that overflow the LSTD-Q system are named, not an 'invalid iterate'."""
    d = point_mass(300, seed=4)
    huge = lspi.TransitionDataset(d.states, d.actions, np.full(len(d), 1.7e308), d.next_states, d.terminals)
    agent = lspi.Lspi([0.2, 0.2], centers=lspi_oracle.rbf_grid([-1, -1], [1, 1], [4, 4]), actions=[-1.0, 1.0])
    with pytest.raises(ValueError, match="data.rewards"):
        agent.learn(huge)
    with pytest.raises(ValueError, match="not trained"):
        agent.theta


def test_counts_and_caps_are_checked_at_the_python_entry_points():
    """Review B of issue 16: integers out of the C++ range and non-integer counts are ValueErrors
    naming the argument (not pybind11's TypeError, not a silent truncation)."""
    env = tasks.make_environment("car_on_hill")
    with pytest.raises(ValueError, match="max_iterations"):
        lspi.Lspi([0.2, 0.2], grid=([-1, -1], [1, 1], [2, 2]), actions=[-1.0, 1.0], max_iterations=2**40)
    for bad in (2.7, 0, -3):
        with pytest.raises(ValueError, match="transitions"):
            lspi.TransitionDataset.collect(env, bad)
    with pytest.raises(ValueError, match="steps_per_episode"):
        lspi.TransitionDataset.collect(env, 10, steps_per_episode=1.5)
    with pytest.raises(ValueError, match="seed"):
        lspi.TransitionDataset.collect(env, 10, seed=-1)
    for policy in ("uniform", lambda s: 4.0):  # epsilon is an agent's behaviour only, not ignored
        with pytest.raises(ValueError, match="epsilon"):
            lspi.TransitionDataset.collect(env, 10, policy, epsilon=0.5)
    with pytest.raises(ValueError, match="max_dictionary"):
        lspi.Klspi([0.2, 0.2, 0.2], actions=[-1.0, 1.0], max_dictionary=0)
    # The cap: a learn whose ALD dictionary would pass it is refused, and the learner keeps its policy.
    klspi = lspi.Klspi([0.05, 0.05, 0.05], actions=[-1.0, 1.0], delta0=0.3, max_dictionary=40)
    klspi.learn(point_mass(30, seed=1))
    theta = klspi.theta
    with pytest.raises(ValueError, match="delta0"):
        klspi.learn(point_mass(3000, seed=2))
    np.testing.assert_array_equal(klspi.theta, theta)
    assert klspi.config["max_dictionary"] == 40


def test_core_learner_calls_check_their_data():
    """The _core learner's evaluate_policy, greedy_next_actions and select check what they are given."""
    agent = lspi.Lspi([0.2, 0.2], grid=([-1, -1], [1, 1], [3, 3]), actions=[-1.0, 1.0], max_iterations=3)
    data, other = point_mass(100, seed=3), point_mass(100, seed=4)
    agent.learn(data)
    core = agent._learner
    one_d = lspi.TransitionDataset(np.zeros((100, 1)), np.ones(100), np.zeros(100), np.zeros((100, 1)))
    with pytest.raises(ValueError, match="data"):
        core.evaluate_policy(one_d._core, np.ones(100))
    with pytest.raises(ValueError, match="next_actions"):
        core.evaluate_policy(data._core, np.full(100, 0.5))
    with pytest.raises(ValueError, match="next_actions"):
        core.evaluate_policy(data._core, np.ones(7))
    with pytest.raises(ValueError, match="data"):
        core.greedy_next_actions(one_d._core, np.zeros(core.feature_count))
    with pytest.raises(ValueError, match="theta"):
        core.greedy_next_actions(data._core, np.full(core.feature_count, np.nan))
    with pytest.raises(ValueError, match="checksums differ"):
        core.select(0, other._core)
    # evaluate_policy is the system of the first solve: theta_1 = A^{-1} b for theta_0 = 0's actions
    a, b = core.evaluate_policy(data._core, core.greedy_next_actions(data._core, np.zeros(core.feature_count)))
    np.testing.assert_allclose(np.linalg.solve(a, b), agent.iterates[0], rtol=1e-10, atol=1e-12)


def test_select_learner_keeps_the_candidate_whose_kept_iterate_validates_best():
    env = tasks.make_environment("car_on_hill")
    data = lspi.TransitionDataset.collect(env, 3000, steps_per_episode=1, seed=3)
    starts = np.array([[-0.5, 0.0], [0.0, 0.0], [0.3, 1.0]])
    validation = lspi.Validation(env, starts, 50, discount=0.97)
    # the second candidate validates best here (0.46 against 0.29 and 0.29: not the first of equals)
    candidates = [lspi.Lspi(sigma, grid=([-1, -3], [1, 3], [5, 5]), actions=[-4.0, 4.0], gamma=0.97, beta=1.0,
                            max_iterations=4) for sigma in ([0.02, 0.2], [0.1, 0.5], [0.3, 2.0])]
    chosen = lspi.select_learner(candidates, data, validation)
    assert all(c.selected is None for c in candidates)  # templates: copies learn, the candidates do not
    # Independently: each candidate learnt on its own, its greedy return from the starts.
    returns = [c.learn(data, validation=validation).evaluate(env, starts, 50, 0.97) for c in candidates]
    assert len(set(returns)) > 1 and int(np.argmax(returns)) == 1
    assert chosen.config == candidates[1].config
    np.testing.assert_array_equal(chosen.theta, candidates[1].theta)
    records = chosen.basis_selection
    assert [r["chosen"] for r in records] == [False, True, False]
    assert [r["candidate"] for r in records] == [0, 1, 2]
    np.testing.assert_allclose([r["validation"] for r in records], returns, rtol=0, atol=1e-12)
    assert [r["config"]["sigma"] for r in records] == [[0.02, 0.2], [0.1, 0.5], [0.3, 2.0]]
    chosen.learn(data)  # a plain learn afterwards: no longer a basis selection's result
    assert chosen.basis_selection is None
    with pytest.raises(ValueError, match="candidates"):
        lspi.select_learner([], data, validation)
    # A candidate that fails names itself, and changes no candidate.
    thetas = [c.theta.copy() for c in candidates]
    wrong_actions = lspi.Lspi([0.1, 0.5], grid=([-1, -3], [1, 3], [3, 3]), actions=[-1.0, 1.0], gamma=0.97)
    with pytest.raises(ValueError, match=r"candidates\[3\].*data.actions"):
        lspi.select_learner(candidates + [wrong_actions], data, validation)
    for c, theta in zip(candidates, thetas):
        np.testing.assert_array_equal(c.theta, theta)
    assert wrong_actions.selected is None
    with pytest.raises(ValueError, match=r"candidates\[1\]"):
        lspi.select_learner([candidates[0], "lspi"], data, validation)
    with pytest.raises(ValueError, match="validation"):
        lspi.select_learner(candidates, data, None)


def test_batch_study_rerun_keeps_every_stored_run(tmp_path, monkeypatch):
    """Review of issue 16: a narrower or interrupted rerun keeps the runs it does not redo, and a
    malformed stored row costs only its own run."""
    import json

    from lspi.studies import batch as study

    def fake(plant, n, run, seed, max_iterations):
        if n == 30:
            raise KeyboardInterrupt
        return [{"plant": plant, "n": n, "run": run, "agent": a, "score": 0.25, "seconds": 1.0}
                for a in study._agents(plant)]

    monkeypatch.setattr(study, "_one", fake)
    out = str(tmp_path / "b")
    path = tmp_path / "b" / "results.json"
    study.run_batch(sizes=(10, 20), runs=2, out=out, progress=False)  # car and pendulum: 8 runs, 44 rows
    assert len(json.loads(path.read_text())["rows"]) == 44
    study.run_batch(sizes=(10,), runs=1, plants=("car",), out=out, progress=False)  # narrower
    assert len(json.loads(path.read_text())["rows"]) == 44
    with pytest.raises(KeyboardInterrupt):  # a new size, interrupted at its first run
        study.run_batch(sizes=(10, 30), runs=1, out=out, progress=False)
    assert len(json.loads(path.read_text())["rows"]) == 44
    stored = json.loads(path.read_text())
    stored["rows"][0]["run"] = None  # one malformed row: its run is redone, the others kept
    path.write_text(json.dumps(stored))
    calls = []
    monkeypatch.setattr(study, "_one", lambda *a: calls.append(a[:3]) or fake(*a))
    study.run_batch(sizes=(10, 20), runs=2, out=out, progress=False)
    assert calls == [tuple(stored["rows"][1][k] for k in ("plant", "n", "run"))]
    assert len(json.loads(path.read_text())["rows"]) == 44
    with pytest.raises(ValueError, match="runs"):
        study.run_batch(runs=0, out=out, progress=False)
    with pytest.raises(ValueError, match="sizes"):
        study.run_batch(sizes=(100.9,), out=out, progress=False)


def test_dataset_files_and_arrays_resist_misuse(tmp_path, monkeypatch):
    """Review of issue 16: atomic saves, strict shapes and files, read-only arrays, indexing."""
    data = point_mass(40, seed=6)
    for suffix in (".npz", ".parquet"):
        path = tmp_path / f"keep{suffix}"
        data[:10].save(path)

        def broken(*args, **kwargs):
            raise KeyboardInterrupt  # the save is stopped half-way

        target = (np, "savez") if suffix == ".npz" else (__import__("pyarrow.parquet").parquet, "write_table")
        with monkeypatch.context() as m:
            m.setattr(*target, broken)
            with pytest.raises(KeyboardInterrupt):
                data.save(path)
        assert len(lspi.TransitionDataset.load(path)) == 10  # the old file, whole
        assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]
    s, a = data.states, data.actions
    with pytest.raises(ValueError, match="actions"):
        lspi.TransitionDataset(s[:20], a.reshape(20, 2), data.rewards[:20], s[:20])
    with pytest.raises(ValueError, match="rewards"):
        lspi.TransitionDataset(s, a, data.rewards.reshape(20, 2), s)
    view = data.actions
    with pytest.raises(ValueError):
        view.setflags(write=True)  # cannot be made writable: it stays the C++ copy's twin
    one = data[3]
    assert len(one) == 1 and np.array_equal(one.states[0], s[3]) and len(data[-1]) == 1
    with pytest.raises(IndexError):
        data[40]
    with pytest.raises(ValueError, match="index"):
        data[:, 0]
    with pytest.raises(ValueError, match="datasets"):
        lspi.TransitionDataset.concatenate(data)
    # Parquet: the lspi marker and exactly the dataset's columns
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"state_0": [0.0], "action": [1.0], "reward": [0.0], "next_state_0": [0.0],
                             "terminal": [False]}), tmp_path / "foreign.parquet")
    with pytest.raises(ValueError, match="lspi.format"):
        lspi.TransitionDataset.load(tmp_path / "foreign.parquet")
    table = pq.read_table(tmp_path / "keep.parquet")
    pq.write_table(table.append_column("next_state_9", pa.array(np.zeros(10))), tmp_path / "extra.parquet")
    with pytest.raises(ValueError, match="next_state_9"):
        lspi.TransitionDataset.load(tmp_path / "extra.parquet")


def test_held_out_validation_and_save_are_checked_before_learning():
    env = tasks.make_environment("car_on_hill")
    agent = lspi.Lspi([0.2, 0.2], grid=([-1, -1], [1, 1], [3, 3]), actions=[-1.0, 1.0])
    one_d = lspi.TransitionDataset(np.zeros((5, 1)), np.ones(5), np.zeros(5), np.zeros((5, 1)))
    with pytest.raises(ValueError, match="held_out"):
        agent.learn(point_mass(50), held_out=one_d)
    cart = tasks.make_environment("cart_pole_balance")  # 4 state variables
    with pytest.raises(ValueError, match="validation.env"):
        agent.learn(point_mass(50), validation=lspi.Validation(cart, np.zeros((1, 2)), 5))
    assert agent.selected is None
    with pytest.raises(ValueError, match="actions"):  # an agent chooses its own actions
        lspi.TransitionDataset.collect(env, 10, agent.learn(point_mass(50)), actions=[1.0, 2.0])
    # save while a learn holds the learner is refused (no policy of one learn with another's records)
    assert agent._learning.acquire(blocking=False)
    try:
        with pytest.raises(ValueError, match="learn"):
            agent.save("never.lspi")
    finally:
        agent._learning.release()
    assert not os.path.exists("never.lspi")
