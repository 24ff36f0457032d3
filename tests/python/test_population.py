"""The width population (lspi.WidthPopulation): what it selects is what the criterion says, its
members learn what lone agents fed the same transitions learn, it is deterministic for a seed,
it never changes an entry a member has, save/load continues exactly, bad input is named."""

from __future__ import annotations

import json
import threading

import gymnasium as gym
import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.population import DEFAULT_WIDTHS
from lspi.tasks import make_environment, score
from lspi.widths import relative_sigma, state_box


def _pendulum_population(seed: int = 3, **population):
    env = make_environment("pendulum_swingup")
    return env, lspi.WidthPopulation.from_env(env, seed=seed, population=population or None)


def test_from_env_builds_one_member_per_relative_width_of_the_problem():
    env, pop = _pendulum_population()
    assert pop.widths == list(DEFAULT_WIDTHS)
    for member, width in zip(pop.members, DEFAULT_WIDTHS):
        assert isinstance(member, lspi.Aolspi)
        np.testing.assert_allclose(member.config["sigma"], relative_sigma(state_box(env), width), rtol=1e-15)
        assert member.config["gamma"] == 0.99 and member.config["action_range"] == [-3.0, 3.0]
    car = lspi.WidthPopulation.from_env(make_environment("car_on_hill"), kind="oklspi", widths=[0.1, 0.2])
    assert [type(m) for m in car.members] == [lspi.Oklspi] * 2 and car.members[0].config["gamma"] == 0.97


def test_members_learn_what_lone_agents_fed_the_same_transitions_learn():
    _, fresh = _pendulum_population(seed=5)
    lone = fresh.members  # agents built alike, fed one by one
    rng = np.random.default_rng(0)
    states = rng.uniform([-3, -40], [3, 40], size=(200, 2))
    nexts = states + rng.normal(0, 0.1, size=states.shape)
    actions = rng.uniform(-3, 3, 200)
    rewards = -np.sum(states ** 2, axis=1)
    _, pop2 = _pendulum_population(seed=5)
    for s, a, r, s2 in zip(states, actions, rewards, nexts):
        pop2.update(s, a, r, s2)
        for agent in lone:
            agent.update(s, a, r, s2)
    for member, agent in zip(pop2.members, lone):
        np.testing.assert_array_equal(member.theta, agent.theta)
        np.testing.assert_array_equal(member.dictionary, agent.dictionary)
    assert pop2.steps == 200


def test_validation_selects_the_member_with_the_best_greedy_return():
    env, pop = _pendulum_population(seed=2, select_every=5, validation_episodes=4)
    pop.learn(env, 10, 60)
    seeds = pop._population.validation_seeds
    horizon = int(env.task.score_steps)  # validation_steps 0: the task's score horizon
    expected = []
    for member in pop.members:
        total = 0.0
        for seed in seeds:  # the discounted greedy return, by hand from the environment's API
            state = env.reset(seed)
            weight = 1.0
            for _ in range(horizon):
                state, reward, terminal, truncated = env.step(member.greedy(state))
                total += weight * reward
                weight *= 0.99
                if terminal or truncated:
                    break
        expected.append(total / len(seeds))
    np.testing.assert_allclose(pop.validation_returns, expected, rtol=1e-12)
    assert pop.selected == int(np.argmax(expected))
    assert pop.history[-1]["selected"] == pop.selected and pop.history[-1]["width"] == pop.widths[pop.selected]
    # The population's greedy action and score are its selected member's.
    s = np.array([0.3, -2.0])
    assert pop.greedy(s) == pop.policy.greedy(s)
    assert score(pop, env) == score(pop.policy, env)


def test_td_error_selection_takes_the_smallest_prequential_error():
    env, pop = _pendulum_population(seed=4, selection="td-error", select_every=3)
    pop.learn(env, 6, 50)
    assert pop.selected == int(np.argmin(pop.td_errors))
    assert np.isnan(pop.validation_returns).all()


def test_deterministic_for_a_seed_and_entries_never_change():
    runs = []
    for _ in range(2):
        env, pop = _pendulum_population(seed=9, select_every=2, validation_episodes=3)
        pop.learn(env, 6, 50)
        runs.append(pop)
    assert runs[0].selected == runs[1].selected
    assert [h["total_reward"] for h in runs[0].history] == [h["total_reward"] for h in runs[1].history]
    for a, b in zip(runs[0].members, runs[1].members):
        np.testing.assert_array_equal(a.theta, b.theta)
    pop = runs[0]
    before = [m.dictionary.copy() for m in pop.members]
    sigmas = [list(m._agent.sigma) for m in pop.members]
    env = make_environment("pendulum_swingup")
    pop.learn(env, 6, 50)
    for member, old, sigma in zip(pop.members, before, sigmas):
        np.testing.assert_array_equal(member.dictionary[: len(old)], old)  # entries only appended
        assert list(member._agent.sigma) == sigma


def test_save_and_load_continue_exactly(tmp_path):
    env, pop = _pendulum_population(seed=6, select_every=3, validation_episodes=3)
    pop.learn(env, 4, 50)
    pop.save(tmp_path / "pop.npz")
    copy = lspi.WidthPopulation.load(tmp_path / "pop.npz")
    assert copy.selected == pop.selected and copy.widths == pop.widths and copy.history == pop.history
    np.testing.assert_array_equal(copy.td_errors, pop.td_errors)
    pop.learn(env, 4, 50)
    copy.learn(make_environment("pendulum_swingup"), 4, 50)
    assert [h["total_reward"] for h in copy.history] == [h["total_reward"] for h in pop.history]
    for a, b in zip(copy.members, pop.members):
        np.testing.assert_array_equal(a.theta, b.theta)
    raw = bytearray((tmp_path / "pop.npz").read_bytes())
    (tmp_path / "bad.npz").write_bytes(bytes(raw[: len(raw) // 2]))
    with pytest.raises(ValueError, match="not a valid lspi population file"):
        lspi.WidthPopulation.load(tmp_path / "bad.npz")
    with pytest.raises(ValueError, match="not a valid lspi population file"):
        lspi.WidthPopulation.load(_agent_file(tmp_path))  # an agent's file is not a population's


def _agent_file(tmp_path):
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3, 3))
    agent.save(tmp_path / "agent.npz")
    return tmp_path / "agent.npz"


def test_cartpole_gym_env_works_through_the_adapter():
    env = gym.make("CartPole-v1")
    pop = lspi.WidthPopulation.from_env(env, widths=[0.1, 0.2], population={"select_every": 2,
                                                                           "validation_episodes": 2})
    pop.learn(env, 4, 100)
    assert pop.selected in (0, 1) and np.isfinite(pop.validation_returns).all()
    # The gym env's time limit is the validation horizon.
    assert pop._horizon(env, None, 100) == 500
    action, _ = pop.predict(env.reset(seed=0)[0])
    assert action in (0, 1)


@pytest.mark.parametrize("kwargs,argument", [
    ({"selection": "best"}, "selection"),
    ({"select_every": 0}, "select_every"),
    ({"validation_episodes": 0}, "validation_episodes"),
    ({"validation_steps": -1}, "validation_steps"),
    ({"td_memory": 0.5}, "td_memory"),
    ({"seed": -1}, "seed"),
])
def test_bad_settings_are_named(kwargs, argument):
    env = make_environment("pendulum_swingup")
    members = [lspi.Aolspi.from_env(env, width=w) for w in (0.1, 0.2)]
    with pytest.raises(ValueError, match=argument):
        lspi.WidthPopulation(members, **kwargs)


def test_members_must_pose_one_problem():
    pend = lspi.Aolspi.from_env(make_environment("pendulum_swingup"), width=0.1)
    other = lspi.Aolspi.from_env(make_environment("pendulum_swingup"), width=0.2, gamma=0.9)
    with pytest.raises(ValueError, match="members"):
        lspi.WidthPopulation([pend, other])
    with pytest.raises(ValueError, match="members"):
        lspi.WidthPopulation([])
    with pytest.raises(ValueError, match="members"):
        _core.AgentPopulation([pend._core_agent, pend._core_agent], _core.PopulationParameters())
    with pytest.raises(ValueError, match="members"):
        _core.AgentPopulation([pend._core_agent, "not an agent"], _core.PopulationParameters())
    with pytest.raises(ValueError, match="widths"):
        lspi.WidthPopulation([pend], widths=[0.1, 0.2])
    with pytest.raises(ValueError, match="kind"):
        lspi.WidthPopulation.from_env(make_environment("pendulum_swingup"), kind="olspi")


def test_a_refused_update_changes_nothing():
    env, pop = _pendulum_population()
    with pytest.raises(ValueError, match="action"):
        pop.update([0.0, 0.0], 5.0, -1.0, [0.0, 0.1])
    with pytest.raises(ValueError, match="state"):
        pop.update([0.0, 0.0, 0.0], 0.0, -1.0, [0.0, 0.1])
    with pytest.raises(ValueError, match="reward"):
        pop.update([0.0, 0.0], 0.0, float("nan"), [0.0, 0.1])
    assert pop.steps == 0 and all(m.steps == 0 for m in pop.members)
    with pytest.raises(ValueError, match="k"):
        pop._population.choose(7)


def test_members_are_refused_to_other_threads_while_the_population_learns():
    env, pop = _pendulum_population(select_every=50)
    errors = []
    started = threading.Event()

    def during(population, record):
        if record["trial"] == 1:
            def other():
                try:
                    pop.members[0].greedy([0.0, 0.0])
                except RuntimeError as error:
                    errors.append(str(error))
                try:
                    pop.greedy([0.0, 0.0])
                except RuntimeError as error:
                    errors.append(str(error))
            thread = threading.Thread(target=other)
            thread.start()
            thread.join()
            started.set()
        return None

    pop.learn(env, 2, 20, callback=during)
    assert started.is_set() and len(errors) == 2
    assert all("thread" in e for e in errors)


def test_a_population_stopped_mid_schedule_resumes_exactly(tmp_path):
    """The trials since the last selection are saved: a loaded population selects when the saved
    one would have (the review found the schedule restarted on load)."""
    env, pop = _pendulum_population(seed=8, select_every=3, validation_episodes=2)
    pop.learn(env, 5, 30, callback=lambda p, e: e["trial"] < 2)  # stops after 2 trials
    pop.save(tmp_path / "p.npz")
    copy = lspi.WidthPopulation.load(tmp_path / "p.npz")
    pop.learn(env, 4, 30)
    copy.learn(make_environment("pendulum_swingup"), 4, 30)
    assert [h["selected"] for h in copy.history] == [h["selected"] for h in pop.history]
    for a, b in zip(copy.members, pop.members):
        np.testing.assert_array_equal(a.theta, b.theta)


def test_select_honours_its_steps_and_asks_for_a_horizon_it_cannot_know():
    env, pop = _pendulum_population(seed=1, validation_episodes=2)
    pop.update([0.1, 0.0], 0.5, -1.0, [0.1, 0.2])
    plain = lspi.FunctionEnvironment(lambda s, a: (0.9 * s, -float(s @ s), False), lambda rng: rng.uniform(-1, 1, 2), 2)
    with pytest.raises(ValueError, match="steps"):
        pop.select(plain)
    pop.select(plain, steps=5)
    five = pop.validation_returns.copy()
    pop.select(plain, steps=6)
    assert not np.array_equal(five, pop.validation_returns)  # 6 steps give other returns than 5


def test_huge_rewards_keep_the_population_savable(tmp_path):
    env, pop = _pendulum_population()
    pop.update([0.0, 0.0], 0.0, 1e160, [0.1, 0.0])
    pop.update([0.0, 0.0], 0.0, -1e300, [0.1, 0.0])
    assert np.isfinite(pop.td_errors).all()
    pop.save(tmp_path / "p.npz")
    assert lspi.WidthPopulation.load(tmp_path / "p.npz").steps == 2


def _edit_saved(path, edit_meta=None, **arrays_changes):
    """Rewrites a population file with edits and a matching checksum (a buggy writer's file)."""
    from lspi.population import _population_digest
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        arrays = {k: data[k] for k in data.files if k != "meta"}
    for name, value in arrays_changes.items():
        if value is None:
            del arrays[name]
        else:
            arrays[name] = value
    if edit_meta is not None:
        edit_meta(meta)
    meta["sha256"] = _population_digest(meta, arrays)
    np.savez(path, meta=np.asarray(json.dumps(meta)), **arrays)


@pytest.mark.parametrize("edit,argument", [
    (dict(edit_meta=lambda m: m["members"][0]["config"].pop("gamma")), "missing gamma"),
    (dict(edit_meta=lambda m: m.__setitem__("history", "zzz")), "history"),
    (dict(**{"population.counters": np.array([60.7, 2.9, 1.9, 0.0])}), "population.counters"),
    (dict(**{"population.counters": np.array([1, 1, 0], dtype=np.int64)}), "population.counters"),
    (dict(**{"population.counters": np.array([12345, 1, 0, 0], dtype=np.int64)}), "steps"),
    (dict(**{"population.counters": np.array([4, 1, 0, 7], dtype=np.int64)}), "selected"),
    (dict(**{"population.rng_state": np.array([1.5, 2, 3, 4])}), "population.rng_state"),
    (dict(**{"population.junk": np.zeros(2)}), "unexpected population.junk"),
    (dict(**{"population.td_square": None}), "population.td_square"),
    (dict(edit_meta=lambda m: m["settings"].__setitem__("select_every", 0)), "select_every"),
])
def test_inconsistent_population_files_are_refused_with_the_reason(edit, argument, tmp_path):
    env, pop = _pendulum_population(seed=2, select_every=2, validation_episodes=2)
    pop.learn(env, 2, 2)
    pop.save(tmp_path / "p.npz")
    _edit_saved(tmp_path / "p.npz", **edit)
    with pytest.raises(ValueError, match="not a valid lspi population file") as error:
        lspi.WidthPopulation.load(tmp_path / "p.npz")
    assert argument in str(error.value)


def test_a_changed_meta_record_fails_the_checksum(tmp_path):
    env, pop = _pendulum_population(seed=2)
    pop.save(tmp_path / "p.npz")
    with np.load(tmp_path / "p.npz") as data:
        meta = json.loads(str(data["meta"]))
        arrays = {k: data[k] for k in data.files if k != "meta"}
    meta["widths"] = [0.3, 0.3, 0.3, 0.3]
    np.savez(tmp_path / "p.npz", meta=np.asarray(json.dumps(meta)), **arrays)
    with pytest.raises(ValueError, match="checksum"):
        lspi.WidthPopulation.load(tmp_path / "p.npz")


def test_members_learn_only_through_their_population():
    env, pop = _pendulum_population()
    assert isinstance(pop.members, tuple)
    pop.update([0.0, 0.0], 0.0, -1.0, [0.1, 0.0])
    pop.members[1].update([0.0, 0.0], 0.0, -1.0, [0.1, 0.0])  # behind the population's back
    with pytest.raises(ValueError, match="members: expected members that learn only through their population"):
        pop.update([0.0, 0.0], 0.0, -1.0, [0.1, 0.0])


def test_one_problem_means_the_same_action_values_and_schedule():
    a = lspi.Aolspi([1.0, 1.0], actions=[-3, 0, 3])
    b = lspi.Aolspi([2.0, 2.0], actions=[-3, 1, 3])
    with pytest.raises(ValueError, match="members"):
        lspi.WidthPopulation([a, b])
    c = lspi.Aolspi([2.0, 2.0], actions=[-3, 0, 3], epsilon=0.5)
    with pytest.raises(ValueError, match="exploration schedule"):
        lspi.WidthPopulation([a, c])


@pytest.mark.parametrize("kwargs,argument", [
    ({"widths": 0.1}, "widths"), ({"widths": ["a", "b"]}, "widths"), ({"widths": [0.1, -1.0]}, "widths"),
    ({"seed": 2**64}, "seed"),
])
def test_bad_from_env_arguments_are_named(kwargs, argument):
    with pytest.raises((ValueError, TypeError), match=argument):
        lspi.WidthPopulation.from_env(make_environment("pendulum_swingup"), **kwargs)
