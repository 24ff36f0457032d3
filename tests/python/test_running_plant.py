"""Learning on a running plant (lspi.running): one trajectory never reset, exploration within the
plant's limits, an envelope kept by a fallback, residual learning, health checks with rollback,
policy selection and stopping, and the errors of bad options."""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

import lspi
from lspi import HealthMonitor, RunningPlantLearner, Validation


class CountingPlant(lspi.Environment):
    """x' = x + 0.1 v, v' = 0.9 v + 0.1 u (u as applied), r = -(x^2 + 0.1 v^2); counts resets and
    records every applied input, so that tests can check what reached the plant."""

    def __init__(self, gain: float = 1.0, reward_fault_after: int | None = None) -> None:
        super().__init__()
        self.gain, self.fault_after = gain, reward_fault_after
        self.resets, self.applied, self.states = 0, [], []
        self.state = np.zeros(2)

    def state_dim(self) -> int:
        return 2

    def reset(self, seed):
        self.resets += 1
        self.state = np.random.default_rng(seed).uniform(-0.5, 0.5, 2)
        return self.state.copy()

    def reset_to(self, initial):
        self.resets += 1
        self.state = np.asarray(initial, dtype=float).copy()
        return self.state.copy()

    def step(self, action):
        self.applied.append(action)
        x, v = self.state
        self.state = np.array([x + 0.1 * v, 0.9 * v + 0.1 * self.gain * action])
        self.states.append(self.state.copy())
        reward = -(self.state[0] ** 2 + 0.1 * self.state[1] ** 2)
        if self.fault_after is not None and len(self.applied) > self.fault_after:
            reward = 1e6 * (np.random.default_rng(len(self.applied)).random() - 0.5)  # a corrupted sensor
        return self.state.copy(), float(reward), False, False


def agent(seed: int = 1, **kwargs):
    return lspi.Aolspi([0.05, 0.05], action_range=(-1, 1), M=2, mu0=0.5, seed=seed, **kwargs)


def test_the_plant_is_reset_once_and_learning_goes_on_across_calls():
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(), plant, horizon=3000, health=False)
    learner.learn(1000, segment=100)
    learner.learn(2000, segment=100)
    assert plant.resets == 1
    assert learner.total_steps == 3000 and len(plant.applied) == 3000
    assert [h["total_steps"] for h in learner.history][-1] == 3000 and len(learner.history) == 30
    # The trajectory is continuous: each step starts where the previous ended.
    assert np.allclose(learner.state, plant.states[-1])
    assert learner.agent.steps == 3000 and learner.agent.dictionary_size > 3


def test_gaussian_and_ou_exploration_stay_in_range_and_decay():
    """theta stays 0 (K_theta beyond the run), so the greedy action is 0 and the input is the noise."""
    for kind in ("gaussian", "ou"):
        plant = CountingPlant()
        learner = RunningPlantLearner(agent(k_theta=10**6), plant, horizon=2000, exploration=kind, noise=0.4,
                                      noise_min=0.0, health=False)
        learner.learn(2000, segment=500)
        u = np.asarray(plant.applied)
        assert u.min() >= -1.0 and u.max() <= 1.0
        # The scale decays as (33), to 0 at 0.75 of the horizon: 0.4 (1 - t / 1500).
        early, late = u[:200], u[1500:]
        if kind == "gaussian":
            assert early.std() == pytest.approx(0.4 * (1 - 100 / 1500), rel=0.15)
        assert early.std() > 0.2, kind
        if kind == "gaussian":
            assert np.all(late == 0.0)  # independent draws of scale 0
        else:
            assert np.abs(late).max() < 0.01  # the Ornstein-Uhlenbeck state decays by (1 - theta) a step


def test_ou_noise_is_correlated_in_time_and_gaussian_noise_is_not():
    """Lag-1 autocorrelation of the noise (theta = 0: greedy action 0): 1 - ou_theta for OU, 0 for
    independent Gaussian draws."""
    lag1 = {}
    for kind in ("gaussian", "ou"):
        plant = CountingPlant()
        RunningPlantLearner(agent(seed=3, k_theta=10**6), plant, horizon=10**6, exploration=kind, noise=0.05,
                            noise_min=0.05, ou_theta=0.1, health=False).learn(4000, segment=4000)
        u = np.asarray(plant.applied)
        lag1[kind] = np.corrcoef(u[:-1], u[1:])[0, 1]
    assert abs(lag1["gaussian"]) < 0.1
    assert lag1["ou"] == pytest.approx(0.9, abs=0.05)


def test_rate_limit_bounds_every_change_of_the_applied_input():
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(), plant, horizon=1000, exploration="epsilon-greedy", noise=1.0,
                                  noise_min=1.0, max_rate=0.05, health=False)
    learner.learn(1000, segment=250)
    assert np.abs(np.diff(plant.applied)).max() <= 0.05 + 1e-12
    assert sum(h["rate_limited_steps"] for h in learner.history) > 500


def test_the_envelope_is_kept_by_the_fallback_and_its_steps_are_learnt_from():
    """Uniform random inputs of +-1 on the double integrator would drift out of |v| <= 0.3; the
    fallback brakes outside 80 % of the box and hands back inside 60 %."""
    def brake(state):
        return float(np.clip(-5.0 * state[1], -1, 1))

    plant = CountingPlant()
    free = CountingPlant()
    RunningPlantLearner(agent(), free, horizon=10**6, exploration="epsilon-greedy", noise=1.0, noise_min=1.0,
                        health=False).learn(3000, segment=500)
    assert np.abs(np.asarray(free.states)[:, 1]).max() > 0.3  # without the envelope it leaves
    learner = RunningPlantLearner(agent(), plant, horizon=10**6, exploration="epsilon-greedy", noise=1.0,
                                  noise_min=1.0, envelope=([-np.inf, -0.3], [np.inf, 0.3]), fallback=brake,
                                  initial_state=[0.0, 0.0], health=False)
    learner.learn(3000, segment=500)
    v = np.asarray(plant.states)[:, 1]
    assert np.abs(v).max() <= 0.3
    assert sum(h["violations"] for h in learner.history) == 0
    assert sum(h["fallback_steps"] for h in learner.history) > 0
    assert learner.agent.steps == 3000  # every step learnt, the fallback's included


def test_residual_learning_applies_baseline_plus_learnt_action():
    """With noise 0 and theta = 0 (K_theta beyond the run) the learnt part is the middle of the
    range, 0: the plant sees exactly the baseline, clipped to the plant's range."""
    plant = CountingPlant()
    baseline = lambda s: -2.0 * s[0] - 1.0 * s[1]  # noqa: E731
    learner = RunningPlantLearner(agent(k_theta=10**6), plant, horizon=100, noise=0.0, noise_min=0.0,
                                  baseline=baseline, action_range=(-0.5, 0.5), initial_state=[1.0, 0.0],
                                  health=False)
    learner.learn(50, segment=50)
    states = np.vstack([[1.0, 0.0], np.asarray(plant.states)[:-1]])
    expected = np.clip(-2.0 * states[:, 0] - states[:, 1], -0.5, 0.5)
    np.testing.assert_allclose(plant.applied, expected, atol=1e-15)
    assert learner.action([0.1, 0.0]) == pytest.approx(-0.2)


def test_a_corrupted_reward_stream_is_detected_and_rolled_back():
    plant = CountingPlant(reward_fault_after=2000)
    learner = RunningPlantLearner(agent(), plant, horizon=4000, health=HealthMonitor(factor=20, max_rollbacks=3))
    learner.learn(4000, segment=200)
    healthy = [h for h in learner.history if h["total_steps"] <= 2000]
    assert all(h["healthy"] for h in healthy)
    faulty = [h for h in learner.history if h["total_steps"] > 2000]
    assert faulty and not faulty[0]["healthy"] and "TD error" in faulty[0]["rolled_back"]
    assert learner.stopped is not None and learner.stopped.startswith("diverged")
    # The agent is the last healthy one: its theta is that of the segment ending at step 2000.
    assert learner.agent.steps == 2000
    assert np.linalg.norm(learner.agent.theta) == pytest.approx(healthy[-1]["theta_norm"])


def test_a_plant_whose_gain_flips_is_flagged():
    """The gain of the input flips sign mid-run: what was learnt predicts the wrong next states, the
    TD error rises, and the monitor rolls back."""
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(), plant, horizon=6000, health=HealthMonitor(factor=3, max_rollbacks=50))
    learner.learn(3000, segment=200)
    assert all(h["healthy"] for h in learner.history)
    plant.gain = -8.0
    learner.learn(3000, segment=200)
    assert any(not h["healthy"] for h in learner.history[15:])


def test_policy_selection_never_returns_a_policy_worse_than_the_last_validated():
    plant, copy = CountingPlant(), CountingPlant()
    starts = np.random.default_rng(0).uniform(-0.5, 0.5, (8, 2))
    validation = Validation(copy, starts, 40, every=2)
    learner = RunningPlantLearner(agent(), plant, horizon=4000, validation=validation, health=False)
    learner.learn(4000, segment=200)
    scores = [h["validation_score"] for h in learner.history if h["validation_score"] is not None]
    assert len(scores) == 10
    assert learner.select_best() == learner.best_validation_score
    final = learner.agent.evaluate(copy, starts, 40)
    assert final == pytest.approx(learner.best_validation_score)
    assert final >= max(scores[-1], learner.initial_validation_score) - 1e-12
    assert copy.resets > 0 and plant.resets == 1  # validation never touched the learning plant


def test_patience_stops_a_run_that_no_longer_improves():
    plant, copy = CountingPlant(), CountingPlant()
    validation = Validation(copy, np.zeros((1, 2)), 5, patience=2)  # from rest, every policy scores 0
    learner = RunningPlantLearner(agent(), plant, horizon=4000, validation=validation, health=False)
    learner.learn(4000, segment=100)
    assert learner.stopped == "no improvement over the last 2 validations"
    assert len(learner.history) == 2 and learner.total_steps == 200
    with pytest.raises(ValueError, match="resume"):
        learner.learn(100)
    learner.resume()  # goes on, on the same trajectory
    learner.learn(200, segment=100)
    assert learner.total_steps == 400 and plant.resets == 1


@pytest.mark.parametrize("kwargs,error,argument", [
    ({"envelope": ([-1, -1], [1, 1]), "fallback": lambda s: 0.0, "initial_state": [2.0, 0.0]}, ValueError, "envelope"),
    ({"envelope": ([-1, -1], [1, 1])}, ValueError, "fallback"),
    ({"fallback": lambda s: 0.0}, ValueError, "envelope"),
    ({"envelope": ([-1], [1]), "fallback": lambda s: 0.0}, ValueError, "envelope"),
    ({"envelope": ([1, 1], [-1, -1]), "fallback": lambda s: 0.0}, ValueError, "envelope"),
    ({"noise": -0.1}, ValueError, "noise"),
    ({"noise": 0.2, "noise_min": 0.5}, ValueError, "noise_min"),
    ({"max_rate": 0.0}, ValueError, "max_rate"),
    ({"exploration": "boltzmann"}, ValueError, "exploration"),
    ({"horizon": 0}, ValueError, "horizon"),
    ({"health": "yes"}, TypeError, "health"),
    ({"ou_theta": 0.0, "exploration": "ou"}, ValueError, "ou_theta"),
    ({"validation": "copy"}, TypeError, "validation"),
])
def test_bad_options_are_named(kwargs, error, argument):
    options = {"horizon": 100, "health": False, **kwargs}
    with pytest.raises(error, match=argument):
        RunningPlantLearner(agent(), CountingPlant(), **options).learn(10)


@pytest.mark.parametrize("controller,message", [
    (lambda s: float("nan"), "finite"), (lambda s: np.zeros(2), "scalar"),
])
def test_a_fallback_or_baseline_returning_garbage_is_named(controller, message):
    with pytest.raises(ValueError, match=f"fallback: expected a {message}"):
        RunningPlantLearner(agent(), CountingPlant(), horizon=100, envelope=([-1e-3, -1e-3], [1e-3, 1e-3]),
                            fallback=controller, initial_state=[0.0, 0.0], health=False).learn(50)
    with pytest.raises(ValueError, match=f"baseline: expected a {message}"):
        RunningPlantLearner(agent(), CountingPlant(), horizon=100, baseline=controller, health=False).learn(5)


def test_a_discrete_agent_explores_epsilon_greedy_only():
    discrete = lspi.Aolspi([0.05, 0.05], actions=[-1.0, 0.0, 1.0], seed=1)
    with pytest.raises(ValueError, match="epsilon-greedy"):
        RunningPlantLearner(discrete, CountingPlant(), horizon=100)
    plant = CountingPlant()
    learner = RunningPlantLearner(discrete, plant, horizon=500, exploration="epsilon-greedy", health=False)
    learner.learn(500, segment=100)
    assert set(np.unique(plant.applied)) <= {-1.0, 0.0, 1.0}


def test_the_pendulum_runs_without_violations_on_its_fmu():
    """The study's setting, short: the envelope |alpha_dot| <= 10 pi with the braking fallback."""
    from lspi.studies.running_plant import ENVELOPE_SPEED, brake
    from lspi.tasks import make_environment

    env = make_environment("pendulum_swingup", backend="native")
    learner = RunningPlantLearner(lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=2, solver="sherman-morrison"),
                                  env, horizon=15000, noise=3.0, initial_state=[-math.pi, 0.0],
                                  envelope=([-math.inf, -ENVELOPE_SPEED], [math.inf, ENVELOPE_SPEED]), fallback=brake)
    learner.learn(15000)
    assert sum(h["fallback_steps"] for h in learner.history) > 100  # exploration did push it out ...
    assert sum(h["violations"] for h in learner.history) == 0       # ... and the fallback kept it in
    assert learner.agent.dictionary_size > 10 and learner.stopped is None


@pytest.mark.parametrize("host", ["fmpy", "gymnasium"])
def test_the_running_learner_drives_fmpy_and_gymnasium_plants(host):
    """One reset and a continuous trajectory on the other hosts too; the trajectory matches the
    native host's step for step (same FMU, same actions)."""
    from lspi.tasks import make_environment

    def run(env):
        learner = RunningPlantLearner(lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=4), env, horizon=600,
                                      noise=2.0, initial_state=[-math.pi, 0.0], health=False)
        learner.learn(600, segment=150)
        return learner

    if host == "gymnasium":
        gym = pytest.importorskip("gymnasium")
        importlib.import_module("lspi.envs")  # registers the environments

        other = run(gym.make("lspi/DcMotorPendulum-v0", max_episode_steps=10**6))
    else:
        other = run(make_environment("pendulum_swingup", backend="fmpy"))
    native = run(make_environment("pendulum_swingup", backend="native"))
    assert other.total_steps == native.total_steps == 600
    np.testing.assert_allclose(other.state, native.state, rtol=1e-9, atol=1e-9)
    assert [h["total_reward"] for h in other.history] == pytest.approx([h["total_reward"] for h in native.history])


def test_validation_on_the_learning_plant_is_refused():
    plant = CountingPlant()
    with pytest.raises(ValueError, match="validation.env"):
        RunningPlantLearner(agent(), plant, horizon=100, validation=Validation(plant, np.zeros((1, 2)), 5))


# ----------------------------------------------------------------- the hostile review of issue 9
class FaultyPlant(CountingPlant):
    """Returns a NaN reward (a sensor glitch) at step `at`."""

    def __init__(self, at: int) -> None:
        super().__init__()
        self.at = at

    def step(self, action):
        state, reward, terminal, truncated = super().step(action)
        return state, (float("nan") if len(self.applied) == self.at else reward), terminal, truncated


def test_a_step_that_fails_in_the_environment_needs_a_restart():
    """A NaN reward is refused inside the environment's step: whether the plant moved is unknown,
    so the learner does not go on from a guess; restart() (a reset) does."""
    plant = FaultyPlant(at=30)
    learner = RunningPlantLearner(agent(), plant, horizon=1000, health=False)
    with pytest.raises(ValueError, match="reward"):
        learner.learn(100, segment=50)
    assert learner.total_steps == learner.agent.steps == 29  # the failed step neither counted nor learnt
    assert sum(h["steps"] for h in learner.history) == learner.total_steps
    assert "reward" in learner.history[-1]["error"]
    with pytest.raises(ValueError, match="start"):
        learner.learn(20, segment=20)
    learner.restart()
    learner.learn(20, segment=20)
    assert learner.total_steps == 49 and plant.resets == 2


def test_one_plant_has_one_running_learner():
    plant = CountingPlant()
    first = RunningPlantLearner(agent(), plant, horizon=100, health=False)
    with pytest.raises(ValueError, match="another RunningPlantLearner"):
        RunningPlantLearner(agent(2), plant, horizon=100, health=False)
    del first
    import gc

    gc.collect()
    RunningPlantLearner(agent(2), plant, horizon=100, health=False)  # once the first is gone


def test_validation_on_a_wrapper_of_the_learning_plant_is_refused():
    gym = pytest.importorskip("gymnasium")
    importlib.import_module("lspi.envs")
    env = gym.make("lspi/DcMotorPendulum-v0")
    for same in (env.unwrapped, lspi.GymEnvironment(env), env):
        with pytest.raises(ValueError, match="validation.env"):
            RunningPlantLearner(lspi.Aolspi([0.2, 50.0], action_range=(-3, 3)), env, horizon=100,
                                validation=Validation(same, np.zeros((1, 2)), 5))
    with pytest.raises(ValueError, match="action_range"):
        RunningPlantLearner(lspi.Aolspi([0.2, 50.0], action_range=(-3, 3)), gym.make("lspi/DcMotorPendulum-v0"),
                            horizon=100, action_range=(-100, 100))


def test_the_first_input_respects_the_range_and_the_rate_limit():
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(), plant, horizon=100, action_range=(0.5, 1.0), max_rate=0.1, health=False)
    learner.learn(50, segment=50)
    u = np.asarray(plant.applied)
    assert u.min() >= 0.5 and u.max() <= 1.0
    assert np.abs(np.diff(np.r_[0.5, u])).max() <= 0.1 + 1e-12 or abs(u[0] - 0.5) <= 0.1 + 1e-12


def test_the_safety_layer_checks_its_arguments():
    from lspi import _core

    safety = _core.SafetyLayer(2, -1.0, 1.0, 0.5)
    with pytest.raises(ValueError, match="state"):
        safety.apply(np.zeros(5), 0.0)
    with pytest.raises(ValueError, match="proposed"):
        safety.apply(np.zeros(2), float("nan"))
    safety.restart(100.0)
    assert safety.apply(np.zeros(2), 1.0) == 1.0  # the restart was clipped to the range
    with pytest.raises(ValueError, match="half-bounded"):
        _core.StateEnvelope(np.array([-np.inf, -1.0]), np.array([0.3, 1.0]))
    with pytest.raises(ValueError, match="takeover"):
        _core.StateEnvelope(np.array([-1.0]), np.array([1.0]), 1.0, 0.5)


def test_a_half_bounded_envelope_with_explicit_boxes_is_kept():
    """v <= 0.3 only: the three boxes given explicitly (take over above 0.2, hand back below 0.1)."""
    from lspi import _core

    inf = np.inf
    envelope = _core.StateEnvelope(np.array([-inf, -inf]), np.array([inf, 0.3]), np.array([-inf, -inf]),
                                   np.array([inf, 0.2]), np.array([-inf, -inf]), np.array([inf, 0.1]))
    plant = CountingPlant()
    learner = RunningPlantLearner(agent(), plant, horizon=10**6, exploration="epsilon-greedy", noise=1.0,
                                  noise_min=1.0, envelope=envelope, fallback=lambda s: -1.0,
                                  initial_state=[0.0, 0.0], health=False)
    learner.learn(3000, segment=500)
    assert np.asarray(plant.states)[:, 1].max() <= 0.3
    assert sum(h["violations"] for h in learner.history) == 0 and sum(h["fallback_steps"] for h in learner.history) > 0


def test_a_discrete_agent_takes_no_rate_limit_or_baseline():
    discrete = lspi.Aolspi([0.05, 0.05], actions=[-1.0, 0.0, 1.0], seed=1)
    for kwargs in ({"max_rate": 0.4}, {"baseline": lambda s: 0.0}):
        with pytest.raises(ValueError, match="discrete"):
            RunningPlantLearner(discrete, CountingPlant(), horizon=100, exploration="epsilon-greedy", **kwargs)


def test_a_sparse_reward_is_not_taken_for_a_divergence():
    """Reward 0 for 600 steps, then the real signal: the TD error's median was 0, which is no scale."""
    class Sparse(CountingPlant):
        def step(self, action):
            state, reward, terminal, truncated = super().step(action)
            return state, (0.0 if len(self.applied) <= 600 else reward), terminal, truncated

    learner = RunningPlantLearner(agent(), Sparse(), horizon=2000)
    learner.learn(900, segment=100)
    first_signal = learner.history[6]  # steps 601-700: the first reward
    assert first_signal["td_error"] > 0 and first_signal["healthy"]
    assert all(h["healthy"] for h in learner.history[:7])


def test_validation_applies_the_plants_input_range():
    copy = CountingPlant()
    learner = RunningPlantLearner(agent(), CountingPlant(), horizon=1000, action_range=(-0.2, 0.2), health=False,
                                  validation=Validation(copy, np.random.default_rng(1).uniform(-1, 1, (4, 2)), 20))
    learner.learn(600, segment=200)
    assert copy.applied and max(abs(u) for u in copy.applied) <= 0.2


def test_learning_accumulates_over_chunked_calls():
    """The best validated policy is handed over when the run stops (or by select_best()), not at the
    end of every learn() call."""
    copy = CountingPlant()
    learner = RunningPlantLearner(agent(), CountingPlant(), horizon=3000, health=False,
                                  validation=Validation(copy, np.zeros((2, 2)) + 0.3, 20))
    for _ in range(10):
        learner.learn(150, segment=150)
    assert learner.agent.steps == learner.total_steps == 1500


def test_ctrl_c_reaches_a_long_run():
    import signal
    import time

    from lspi.tasks import make_environment

    learner = RunningPlantLearner(lspi.Aolspi([0.2, 50.0], action_range=(-3, 3), seed=1, solver="sherman-morrison"),
                                  make_environment("pendulum_swingup"), horizon=10**8, health=False)

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    started = time.perf_counter()
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    try:
        with pytest.raises(KeyboardInterrupt):
            learner.learn(10**8, segment=10**8)  # about two minutes if it were not interrupted
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.perf_counter() - started < 20
    assert learner.history[-1]["steps"] == learner.total_steps > 0 and "KeyboardInterrupt" in learner.history[-1]["error"]


def test_the_state_before_the_start_is_an_error():
    with pytest.raises(ValueError, match="not started"):
        RunningPlantLearner(agent(), CountingPlant(), horizon=10, health=False).state
