"""The learnt controller as it runs on the plant (RunningPlantLearner.controller / deployed_score,
Validation(safety_layer=True)) and residual learning in trials (lspi.ResidualEnvironment), each
against a loop written out here from the definitions (safety.hpp: clip, rate limit, the envelope's
take-over / hand-back hysteresis; residual.hpp: u = clip(baseline(s) + a))."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import lspi
from lspi import ResidualEnvironment, RunningPlantLearner, Validation

from test_running_plant import CountingPlant, agent

SPEED = 0.3  # the envelope |v| <= 0.3; take-over at 0.8 of it, hand-back at 0.6


def fallback(state):
    return float(np.clip(-5.0 * state[1], -1.0, 1.0))


def baseline(state):
    return -0.5 * float(state[0])


def learnt(seed: int = 3, base=baseline, validation=None, max_rate=None) -> RunningPlantLearner:
    learner = RunningPlantLearner(agent(seed), CountingPlant(), horizon=3000, noise=0.5, baseline=base,
                                  envelope=([-math.inf, -SPEED], [math.inf, SPEED]), fallback=fallback,
                                  validation=validation, max_rate=max_rate, initial_state=[0.0, 0.0])
    learner.learn(3000, segment=300)
    return learner


def oracle(learner: RunningPlantLearner, starts, steps, discount=1.0, max_rate=math.inf) -> float:
    """The deployed controller's mean return, from the definitions."""
    greedy, base = learner.agent.greedy, learner._baseline or (lambda s: 0.0)
    plant, total = CountingPlant(), 0.0
    for start in starts:
        state = plant.reset_to(start)
        active, previous, weight = False, float(np.clip(base(state), -1, 1)), 1.0
        for _ in range(steps):
            if active and abs(state[1]) <= 0.6 * SPEED:
                active = False
            elif not active and abs(state[1]) > 0.8 * SPEED:
                active = True
            proposed = fallback(state) if active else base(state) + greedy(state)
            u = float(np.clip(np.clip(proposed, -1, 1), previous - max_rate, previous + max_rate))
            previous = u
            state, reward, _, _ = plant.step(u)
            total += weight * reward
            weight *= discount
    return total / len(starts)


STARTS = np.array([[0.5, 0.0], [-1.0, 0.29], [0.2, 0.35], [0.0, -0.5]])  # the last two beyond take-over


@pytest.mark.parametrize("with_baseline,max_rate", [(True, None), (False, None), (True, 0.3)])
def test_the_deployed_score_is_the_controller_inside_its_safety_layer(with_baseline, max_rate):
    learner = learnt(base=baseline if with_baseline else None, max_rate=max_rate)
    assert np.linalg.norm(learner.agent.theta) > 0
    expected = oracle(learner, STARTS, 40, 0.95, math.inf if max_rate is None else max_rate)
    assert learner.deployed_score(CountingPlant(), STARTS, 40, 0.95) == pytest.approx(expected, rel=1e-12, abs=1e-12)
    controller = learner.controller()
    controller.reset(STARTS[2])
    controller.action(STARTS[2])
    assert controller.fallback_active  # beyond the take-over box the fallback drives


def test_the_deployed_score_differs_from_the_greedy_score_only_through_the_safety_layer():
    """Where the fallback never drives (every state acted on inside the take-over box) and nothing is
    clipped, the deployed controller is the greedy policy: the same score as evaluate()."""
    learner = learnt(base=None)
    starts = np.array([[0.001, 0.0], [-0.002, 0.001]])
    steps, plant, acted_on = 3, CountingPlant(), []
    for start in starts:
        state = plant.reset_to(start)
        for _ in range(steps):
            acted_on.append(abs(state[1]))
            state, *_ = plant.step(learner.agent.greedy(state))
    assert max(acted_on) < 0.8 * SPEED
    assert learner.deployed_score(CountingPlant(), starts, steps) == learner.agent.evaluate(CountingPlant(), starts, steps)


def test_validation_inside_the_safety_layer_scores_the_deployed_controller():
    starts = np.array([[0.3, 0.0], [0.0, 0.4], [-0.4, -0.1]])
    validation = Validation(CountingPlant(), starts, 30, every=1, safety_layer=True)
    learner = learnt(validation=validation)
    last = learner.history[-1]["validation_score"]
    assert last == pytest.approx(learner.deployed_score(validation.env, starts, 30), rel=1e-12)
    assert validation.summary()["validation_safety_layer"] is True
    with pytest.raises(ValueError, match="safety_layer"):
        Validation(CountingPlant(), starts, 30, safety_layer="yes")


def test_the_deployed_score_refuses_the_learning_plant_and_bad_starts():
    learner = learnt()
    with pytest.raises(ValueError, match="env"):
        learner.deployed_score(learner.environment, STARTS, 10)
    with pytest.raises(ValueError, match="initial_states"):
        learner.deployed_score(CountingPlant(), np.zeros((2, 3)), 10)
    with pytest.raises(ValueError, match="steps"):
        learner.deployed_score(CountingPlant(), STARTS, 0)
    with pytest.raises(ValueError, match="state"):
        learner.controller().action(np.zeros(3))


def test_a_deployed_controller_is_refused_while_its_agent_learns_elsewhere():
    learner = learnt()
    controller = learner.controller()

    class Slow(CountingPlant):
        def step(self, action):
            entered.set()
            release.wait(5)
            return super().step(action)

    entered, release = threading.Event(), threading.Event()
    other = lspi.RunningPlantLearner(learner.agent, Slow(), horizon=10, noise=0.1, health=False)
    thread = threading.Thread(target=lambda: other.learn(1))
    thread.start()
    try:
        assert entered.wait(5)
        with pytest.raises(Exception, match="in use|running"):
            controller.action(np.zeros(2))
    finally:
        release.set()
        thread.join()
    controller.reset(np.zeros(2))
    assert math.isfinite(controller.action(np.zeros(2)))


class Recording(CountingPlant):
    pass


def test_a_residual_environment_drives_the_plant_with_baseline_plus_action():
    plant = Recording()
    env = ResidualEnvironment(plant, lambda s: -2.0 * s[0], (-1.0, 1.0))
    with pytest.raises(ValueError, match="reset"):
        env.step(0.1)
    env.reset_to(np.array([0.2, 0.0]))
    env.step(0.1)
    env.step(5.0)
    assert plant.applied == [pytest.approx(-0.3, abs=1e-15), 1.0]
    assert env.last_input == 1.0
    # Learning in trials through it; its greedy score is the deployed controller with that baseline.
    learner = agent(4).learn(env, 20, 50)
    assert learner.steps == 1000
    starts = np.array([[0.4, 0.0], [-0.3, 0.1]])
    scored = ResidualEnvironment(CountingPlant(), lambda s: -2.0 * s[0], (-1.0, 1.0))
    expected, plant2 = 0.0, CountingPlant()
    for start in starts:
        state = plant2.reset_to(start)
        for _ in range(25):
            state, reward, _, _ = plant2.step(float(np.clip(-2.0 * state[0] + learner.greedy(state), -1, 1)))
            expected += reward
    assert learner.evaluate(scored, starts, 25) == pytest.approx(expected / 2, rel=1e-12)


@pytest.mark.parametrize("kwargs,message", [
    ({"baseline": None}, "baseline"),
    ({"baseline": 3.0}, "baseline"),
    ({"input_range": (1.0, -1.0)}, "input_range"),
    ({"input_range": (0.0, math.inf)}, "input_range"),
    ({"input_range": 1.0}, "input_range"),
])
def test_a_residual_environment_names_its_bad_arguments(kwargs, message):
    arguments = {"env": CountingPlant(), "baseline": baseline, "input_range": (-1.0, 1.0), **kwargs}
    with pytest.raises((ValueError, TypeError), match=message):
        ResidualEnvironment(**arguments)


@pytest.mark.parametrize("bad", [lambda s: math.nan, lambda s: np.zeros(2), lambda s: "x"])
def test_a_baseline_that_returns_garbage_is_named_and_the_plant_not_stepped(bad):
    plant = CountingPlant()
    env = ResidualEnvironment(plant, bad, (-1.0, 1.0))
    env.reset_to(np.zeros(2))
    with pytest.raises(ValueError, match="baseline"):
        env.step(0.0)
    assert plant.applied == []


def test_the_residual_of_the_study_starts_from_the_pd_law():
    """An agent that has learnt nothing adds nothing: the residual environment scores the PD law."""
    from lspi.running import controller_return
    from lspi.studies.running_plant import pd_law
    from lspi.tasks import make_environment

    env = make_environment("pendulum_swingup")
    fresh = lspi.Aolspi([0.2, 50.0], action_range=(-1.0, 1.0))
    assert fresh.greedy(np.array([0.3, 1.0])) == 0.0
    states = np.asarray(env.task.score_states)
    assert fresh.evaluate(ResidualEnvironment(env, pd_law, (-3.0, 3.0)), states, 50) == pytest.approx(
        controller_return(make_environment("pendulum_swingup"), pd_law, states, 50), rel=1e-12)


# ------------------------------------------------------------------------- from the hostile review
def test_a_loop_through_a_residual_of_a_task_environment_guards_that_environment():
    from lspi.tasks import make_environment

    plant = make_environment("pendulum_swingup")

    def slow_baseline(state):
        entered.set()
        release.wait(5)
        return 0.0

    entered, release = threading.Event(), threading.Event()
    residual = ResidualEnvironment(plant, slow_baseline, (-3.0, 3.0))
    fresh = lspi.Aolspi([0.2, 50.0], action_range=(-1.0, 1.0))
    thread = threading.Thread(target=lambda: fresh.evaluate(residual, np.zeros((1, 2)), 3))
    thread.start()
    try:
        assert entered.wait(5)
        for call in (lambda: plant.reset_to(np.zeros(2)), lambda: plant.step(0.0), lambda: plant.reset(1)):
            with pytest.raises(Exception, match="in use|running"):
                call()
    finally:
        release.set()
        thread.join()
    plant.reset_to(np.zeros(2))  # free again


def test_the_running_plant_guards_see_through_a_residual_environment():
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(1), plant, horizon=100, noise=0.1)
    learner.learn(50)
    wrapped = ResidualEnvironment(plant, baseline, (-1.0, 1.0))
    with pytest.raises(ValueError, match="env"):
        learner.deployed_score(wrapped, STARTS, 10)
    other = CountingPlant()
    with pytest.raises(ValueError, match="validation.env"):
        RunningPlantLearner(agent(2), other, horizon=10,
                            validation=Validation(ResidualEnvironment(other, baseline, (-1.0, 1.0)), STARTS, 5))
    with pytest.raises(ValueError, match="another RunningPlantLearner"):
        RunningPlantLearner(agent(3), wrapped, horizon=10)


@pytest.mark.parametrize("kwargs,error,message", [
    ({"steps": 2.9}, ValueError, "steps"), ({"steps": "7"}, TypeError, "steps"), ({"steps": True}, TypeError, "steps"),
    ({"discount": "0.5"}, TypeError, "discount"), ({"discount_first_reward": "no"}, TypeError, "discount_first_reward"),
])
def test_the_deployed_score_takes_its_arguments_as_given(kwargs, error, message):
    learner = learnt()
    arguments = {"env": CountingPlant(), "states": STARTS, "steps": 10, **kwargs}
    with pytest.raises(error, match=message):
        learner.deployed_score(**arguments)


@pytest.mark.parametrize("bad", [lambda s: np.zeros(2), lambda s: "x", lambda s: None])
def test_the_core_entry_points_name_a_controller_that_returns_garbage(bad):
    from lspi import _core

    core = agent(1)._agent
    plant = CountingPlant()
    residual = _core.ResidualEnvironment(plant, bad, -1.0, 1.0)
    residual.reset_to(np.zeros(2))
    with pytest.raises(ValueError, match="baseline"):
        residual.step(0.0)
    with pytest.raises(ValueError, match="baseline"):
        _core.DeployedController(core, _core.SafetyLayer(2, -1.0, 1.0), bad).action(np.zeros(2))
    layer = _core.SafetyLayer(2, -1.0, 1.0)
    layer.set_envelope(_core.StateEnvelope(np.array([-1.0, -1.0]), np.array([1.0, 1.0])), bad)
    with pytest.raises(ValueError, match="fallback"):
        layer.apply(np.array([0.95, 0.0]), 0.0)
    with pytest.raises(ValueError, match="state"):
        _core.DeployedController(core, _core.SafetyLayer(2, -1.0, 1.0)).reset(np.array([math.nan, 0.0]))


def test_discrete_agents_name_what_they_refuse_and_keep_to_their_set():
    from lspi import _core

    discrete = lspi.Aolspi([0.05, 0.05], actions=[-1.0, 1.0], seed=1)._agent
    with pytest.raises(ValueError, match="max_rate"):
        _core.DeployedController(discrete, _core.SafetyLayer(2, -1.0, 1.0, 0.5))
    with pytest.raises(ValueError, match="baseline"):
        _core.DeployedController(discrete, _core.SafetyLayer(2, -1.0, 1.0), baseline)
    layer = _core.SafetyLayer(2, -1.0, 1.0)
    layer.set_envelope(_core.StateEnvelope(np.array([-1.0, -1.0]), np.array([1.0, 1.0])), lambda s: 0.37)
    controller = _core.DeployedController(discrete, layer)
    controller.reset(np.zeros(2))
    with pytest.raises(ValueError, match="fallback"):
        controller.action(np.array([0.95, 0.0]))  # the fallback's 0.37 is not one of the agent's actions


def test_a_residual_environment_refuses_a_plant_without_states_and_a_range_wider_than_the_env():
    class Empty(CountingPlant):
        def state_dim(self):
            return 0

    with pytest.raises(ValueError, match="plant"):
        ResidualEnvironment(Empty(), baseline, (-1.0, 1.0))
    gymnasium = pytest.importorskip("gymnasium")
    with pytest.raises(ValueError, match="input_range"):
        ResidualEnvironment(gymnasium.make("Pendulum-v1"), baseline, (-50.0, 50.0))


def test_controller_return_checks_what_it_is_given():
    from lspi.running import controller_return

    with pytest.raises(TypeError, match="safety_layer"):
        controller_return(CountingPlant(), baseline, STARTS, 5, safety_layer="x")
    with pytest.raises(ValueError, match="states"):
        controller_return(CountingPlant(), baseline, np.zeros((0, 2)), 5)
    with pytest.raises(ValueError, match="steps"):
        controller_return(CountingPlant(), baseline, STARTS, 0)
    with pytest.raises(ValueError, match="policy"):
        controller_return(CountingPlant(), lambda s: math.nan, STARTS, 5)


def test_the_running_plant_study_goes_on_from_the_runs_it_stored(tmp_path):
    from lspi.studies.running_plant import run_running_plant

    first = run_running_plant(runs=1, trials=2, out=str(tmp_path), eval_every=1, progress=False)
    stored = (tmp_path / "results.csv").read_text()
    again = run_running_plant(runs=1, trials=2, out=str(tmp_path), eval_every=1, progress=False)
    assert (tmp_path / "results.csv").read_text() == stored  # every run kept, none rerun (timings too)
    assert again["summary_text"] == first["summary_text"]
    other = run_running_plant(runs=1, trials=3, out=str(tmp_path), eval_every=1, progress=False)
    assert all(row["trials"] == 3 for row in other["rows"])  # another size: rerun, not mixed
