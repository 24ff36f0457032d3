"""The two-link arm (issue 14): its FMU against an independent RK4 of the rigid two-link equations,
the several-input hosts (native FmuVectorSimulator and fmpy's FmuPlant) against each other and
against bad input, the task's reward and score, the gymnasium environment, and the computed-torque
reference against the zero-torque policy."""

from __future__ import annotations

import math
import zipfile

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lspi.envs  # noqa: F401  (registers the environments)
import lspi
from lspi import _core, plants
from lspi import two_link_arm as arm
from lspi.plants import PlantValueError
from lspi.plants.errors import PlantError
from lspi.plants.fmu import FmuPlant
from lspi.plants.native import ARM_OUTPUTS, ARM_STARTS, NativeFmuVectorPlant, arm_simulator

# The constants (docs/two_link_arm.md), written out again for the oracle.
L1, M1, M2, I1, I2, C1, C2, B1, B2 = 0.4, 1.25, 0.8, 0.066, 0.043, 0.2, 0.2, 0.08, 0.02
TAU_MAX, W_MAX, DT, SUBSTEPS = (1.5, 1.0), 2.0 * math.pi, 0.05, 10


def oracle_derivatives(x, tau):
    """alpha'' from the Lagrangian of two rigid links (written out as the scalar equations, not
    from the FMU's source): with a = m2 l1 c2, d11 = m1 c1^2 + I1 + m2 (l1^2 + c2^2 + 2 l1 c2 cos a2) + I2,
    d12 = m2 (c2^2 + l1 c2 cos a2) + I2, d22 = m2 c2^2 + I2 and h = a sin a2."""
    a1, w1, a2, w2 = x
    t1 = min(max(tau[0], -TAU_MAX[0]), TAU_MAX[0])
    t2 = min(max(tau[1], -TAU_MAX[1]), TAU_MAX[1])
    c, s = math.cos(a2), math.sin(a2)
    d11 = M1 * C1 ** 2 + I1 + M2 * (L1 ** 2 + C2 ** 2 + 2.0 * L1 * C2 * c) + I2
    d12 = M2 * (C2 ** 2 + L1 * C2 * c) + I2
    d22 = M2 * C2 ** 2 + I2
    h = M2 * L1 * C2 * s
    r1 = t1 + h * (2.0 * w1 * w2 + w2 * w2) - B1 * w1   # Coriolis and centrifugal on joint 1
    r2 = t2 - h * w1 * w1 - B2 * w2
    det = d11 * d22 - d12 * d12
    return [w1, (d22 * r1 - d12 * r2) / det, w2, (d11 * r2 - d12 * r1) / det]


def oracle_step(x, tau):
    """One sampling period: RK4 in SUBSTEPS sub-steps, angles into [-pi, pi), speeds clipped."""
    h = DT / SUBSTEPS
    x = list(x)
    for _ in range(SUBSTEPS):
        k1 = oracle_derivatives(x, tau)
        k2 = oracle_derivatives([x[i] + 0.5 * h * k1[i] for i in range(4)], tau)
        k3 = oracle_derivatives([x[i] + 0.5 * h * k2[i] for i in range(4)], tau)
        k4 = oracle_derivatives([x[i] + h * k3[i] for i in range(4)], tau)
        x = [x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(4)]
    for i in (0, 2):
        x[i] = (x[i] + math.pi) % (2.0 * math.pi) - math.pi
    for i in (1, 3):
        x[i] = min(max(x[i], -W_MAX), W_MAX)
    return np.array(x)


STARTS = [np.array(s) for s in ([0.0, 0.0, 0.0, 0.0], [1.0, -2.0, -0.5, 3.0], [-3.0, 6.0, 2.5, -6.0],
                                [0.3, 0.1, 3.1, 0.0])]
TORQUES = [np.array(t) for t in ([0.0, 0.0], [1.5, -1.0], [-0.7, 0.4], [5.0, -9.0])]


@pytest.fixture
def native():
    with arm_simulator() as sim:
        yield sim


@pytest.fixture
def fmpy_plant():
    with FmuPlant(plants.path("two_link_arm"), list(arm.INPUTS), list(ARM_OUTPUTS)) as plant:
        yield plant


def test_fmu_one_step_matches_the_two_link_equations(native, fmpy_plant):
    for x in STARTS:
        for tau in TORQUES:
            expected = oracle_step(x, tau)
            native.set_state(x)
            got_native = native.step(tau)
            got_fmpy = fmpy_plant.reset(dict(zip(ARM_STARTS, x)))
            np.testing.assert_array_equal(got_fmpy, x)
            got_fmpy = fmpy_plant.step(tau)
            # Different arithmetic (the scalar Lagrange form in Python, the book's matrix form in C).
            np.testing.assert_allclose(got_native, expected, rtol=1e-12, atol=1e-12)
            # The same binary with the same values: the same numbers.
            np.testing.assert_array_equal(got_native, got_fmpy)


def test_native_and_fmpy_trajectories_agree_bit_for_bit(native, fmpy_plant):
    """200 steps (10 s) under a varying torque from the same start: the hosts make the same FMI calls
    with the same doubles, so the trajectories are identical (tolerance 0, not only 1e-12)."""
    x0 = np.array([2.0, -1.0, -2.5, 4.0])
    native.set_state(x0)
    fmpy_plant.reset(dict(zip(ARM_STARTS, x0)))
    for k in range(200):
        tau = np.array([1.5 * math.sin(0.3 * k), math.cos(0.17 * k)])
        np.testing.assert_array_equal(native.step(tau), fmpy_plant.step(tau))
    assert native.time == pytest.approx(10.0, abs=1e-12)


def test_several_inputs_bad_input_is_refused_with_the_argument_named(native, fmpy_plant):
    native.set_state(np.zeros(4))
    with pytest.raises(ValueError, match="action"):
        native.step(np.zeros(3))
    with pytest.raises(ValueError, match="action"):
        native.step(np.array([0.0, math.nan]))
    with pytest.raises(PlantValueError, match=r"expected 2 value\(s\)"):
        fmpy_plant.step([1.0, 2.0, 3.0])
    with pytest.raises(PlantValueError, match="'tau2' is nan"):
        fmpy_plant.step([0.0, math.nan])
    path = plants.path("two_link_arm")
    with pytest.raises(ValueError, match=r"inputs.*tau1, tau2"):  # the message lists the Real inputs
        NativeFmuVectorPlant(path, ("tau1", "alpha1"), ARM_OUTPUTS, ARM_STARTS)
    with pytest.raises(ValueError, match="inputs"):
        NativeFmuVectorPlant(path, (), ARM_OUTPUTS, ARM_STARTS)
    with pytest.raises(ValueError, match="inputs"):
        NativeFmuVectorPlant(path, "tau1", ARM_OUTPUTS, ARM_STARTS)
    with pytest.raises(PlantValueError, match="causality 'output'"):
        FmuPlant(path, ["tau1", "alpha1"], list(ARM_OUTPUTS))
    with pytest.raises(PlantValueError, match="no variable named 'torque'"):
        FmuPlant(path, ["tau1", "torque"], list(ARM_OUTPUTS))


def test_task_reward_box_and_environment_on_both_hosts():
    task = _core.TwoLinkArmTask()
    x = np.array([0.5, -2.0, 1.5, 3.0])
    assert _core.two_link_arm_reward(x) == pytest.approx(-(x[0] ** 2 + 0.05 * x[1] ** 2 + x[2] ** 2 + 0.05 * x[3] ** 2),
                                                         rel=1e-15)
    assert task.outcome(x, np.zeros(2), np.zeros(4)) == (_core.two_link_arm_reward(x), False, False)
    np.testing.assert_array_equal(task.action_low(), [-1.5, -1.0])
    np.testing.assert_array_equal(task.action_high(), [1.5, 1.0])
    native, fm = arm.make_arm_environment("native"), arm.make_arm_environment("fmpy")
    try:
        with pytest.raises(PlantError, match="reset"):  # no trial yet: the task's state is unknown
            fm.step(np.zeros(2))
        # the fmpy environment starts where the C++ one does for a seed
        np.testing.assert_array_equal(native.reset(7), fm.reset(7))
        for k in range(20):
            tau = np.array([1.4 * math.sin(k), -0.9 * math.cos(k)])
            a, b = native.step(tau), fm.step(tau)
            np.testing.assert_array_equal(a[0], b[0])
            assert a[1:] == b[1:]
        for env in (native, fm):
            with pytest.raises(ValueError, match="action"):
                env.step(np.array([2.0, 0.0]))  # outside the task's box
    finally:
        fm.close()
    with pytest.raises(ValueError, match="backend"):
        arm.make_arm_environment("matlab")


def _computed_torque(x):
    """M(alpha) (KP e + KD e_dot) + C(alpha, alpha_dot) alpha_dot, e = -alpha, from the formulas."""
    p1 = M1 * C1 ** 2 + M2 * L1 ** 2 + I1
    p2, p3 = M2 * C2 ** 2 + I2, M2 * L1 * C2
    c, s = math.cos(x[2]), math.sin(x[2])
    mass = np.array([[p1 + p2 + 2 * p3 * c, p2 + p3 * c], [p2 + p3 * c, p2]])
    cor = np.array([[B1 - p3 * x[3] * s, -p3 * (x[1] + x[3]) * s], [p3 * x[1] * s, B2]])
    v = -arm.KP * np.array([x[0], x[2]]) - arm.KD * np.array([x[1], x[3]])
    return mass @ v + cor @ np.array([x[1], x[3]]), v


def test_computed_torque_law_against_its_formula_and_the_box():
    law = arm.computed_torque_pd()
    x = np.array([0.04, 0.05, -0.03, 0.05])  # small errors: the torques stay inside the box
    expected, v = _computed_torque(x)
    assert np.all(np.abs(expected) < [1.5, 1.0])
    np.testing.assert_allclose(law(x), expected, rtol=1e-14)
    # The model's accelerations under the law (unsaturated) are those of e'' + KD e' + KP e = 0.
    acc = arm.arm_derivatives(x, law(x))
    np.testing.assert_allclose([acc[1], acc[3]], v, rtol=1e-12)
    # Anywhere in the state box: the formula clipped to the torque box.
    rng = np.random.default_rng(5)
    saturated = 0
    for _ in range(200):
        x = rng.uniform([-math.pi, -W_MAX, -math.pi, -W_MAX], [math.pi, W_MAX, math.pi, W_MAX])
        raw = _computed_torque(x)[0]
        np.testing.assert_allclose(law(x), np.clip(raw, [-1.5, -1.0], [1.5, 1.0]), rtol=1e-14, atol=1e-15)
        saturated += int(np.any(np.abs(raw) > [1.5, 1.0]))
    assert saturated > 0
    with pytest.raises(ValueError, match="kp"):
        arm.computed_torque_pd(kp=-1.0)


def test_reference_beats_zero_torque_on_the_task_score():
    """The scripted check of issue 14: VectorTaskEnvironment(arm task, native arm) steps and scores
    the reference; the reference ends near the goal and scores far above doing nothing."""
    env = arm.make_arm_environment("native")
    law = arm.computed_torque_pd()
    zero = arm.score_policy(env, arm.zero_torque)
    reference = arm.score_policy(env, law)
    # Zero torque from rest stays at rest: the return is sum_j gamma^j r(x0), a closed form.
    starts = np.asarray(env.task.score_states())
    rewards = [_core.two_link_arm_reward(s) for s in starts]
    closed_form = float(np.mean(rewards)) * (1.0 - 0.98 ** 100) / (1.0 - 0.98)
    assert zero == pytest.approx(closed_form, rel=1e-12)
    assert reference > 0.5 * zero  # more than halves the cost
    assert arm.normalised_score(reference, zero, reference) == 1.0
    assert arm.normalised_score(zero, zero, reference) == 0.0
    state = env.reset_to(starts[0])
    for _ in range(100):
        state = env.step(law(state))[0]
    assert np.max(np.abs(state)) < 0.05  # at the goal after 5 s


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
def test_gymnasium_arm_env():
    env = gymnasium.make("lspi/TwoLinkArm-v0")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (2,)
    obs, _ = env.reset(seed=1, options={"initial_state": [0.5, 0.0, -0.5, 0.0]})
    obs2, reward, terminated, truncated, _ = env.step(np.array([9.0, -9.0]))  # clipped to the box
    assert reward == pytest.approx(_core.two_link_arm_reward(obs))
    assert not terminated and not truncated
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3))
    env.close()


def test_the_arm_study_writes_its_rows_normalises_them_and_keeps_them_on_a_rerun(tmp_path) -> None:
    """`lspi study arm` at a tiny size: the reference and zero-torque rows are the scores of
    score_policy, every row's normalised score is (score - zero) / (reference - zero) of those
    rows, and a rerun of the same size keeps the learnt rows instead of learning again."""
    import csv

    from lspi.studies.cli import main

    out = tmp_path / "arm"
    assert main(["study", "arm", "--runs", "1", "--trials", "3", "--out", str(out), "-q"]) == 0
    rows = list(csv.DictReader((out / "results.csv").read_text().splitlines()))
    by = {r["variant"]: r for r in rows}
    zero, reference = float(by["zero torque"]["score"]), float(by["computed-torque PD (reference)"]["score"])
    env = arm.make_arm_environment()
    assert zero == pytest.approx(arm.score_policy(env, arm.zero_torque), abs=1e-6)
    assert reference == pytest.approx(arm.score_policy(env, arm.computed_torque_pd()), abs=1e-6)
    assert len(rows) == 4
    for r in rows:
        assert float(r["normalised"]) == pytest.approx((float(r["score"]) - zero) / (reference - zero), abs=1e-5)
    learnt = [r for r in rows if r["learn_seconds"]]
    assert len(learnt) == 2 and all(int(r["dictionary_size"]) > 0 for r in learnt)
    assert main(["study", "arm", "--runs", "1", "--trials", "3", "--out", str(out), "-q"]) == 0
    again = list(csv.DictReader((out / "results.csv").read_text().splitlines()))
    assert [r["learn_seconds"] for r in again if r["learn_seconds"]] == [r["learn_seconds"] for r in learnt]
    with pytest.raises(SystemExit):
        main(["study", "arm", "--runs", "0", "--out", str(out)])


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_two_inputs_that_are_one_variable_are_refused_on_both_hosts(tmp_path, backend: str) -> None:
    """An alias (two names, one valueReference) would set one variable twice in one call, losing
    one torque without a word."""
    import zipfile

    out = tmp_path / "aliased_arm.fmu"
    with zipfile.ZipFile(plants.path("two_link_arm")) as source, zipfile.ZipFile(out, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert '<ScalarVariable name="tau2" valueReference="18"' in text
                data = text.replace('<ScalarVariable name="tau2" valueReference="18"',
                                    '<ScalarVariable name="tau2" valueReference="17"').encode()
            target.writestr(item, data)
    with pytest.raises(ValueError, match="share the valueReference 17"):
        if backend == "native":
            from lspi.plants.native import NativeFmuVectorPlant
            NativeFmuVectorPlant(out, arm.INPUTS, arm.OUTPUTS, arm.STARTS)
        else:
            plants.FmuPlant(out, inputs=list(arm.INPUTS), outputs=list(arm.OUTPUTS), validate=False)


def test_the_gym_arm_refuses_a_non_finite_or_misshaped_action() -> None:
    env = gymnasium.make("lspi/TwoLinkArm-v0").unwrapped
    env.reset(seed=1)
    for action in ([np.inf, 0.0], [np.nan, 0.0], [[0.1, 0.2]], [0.1]):
        with pytest.raises(ValueError, match="action: expected 2 finite torques"):
            env.step(np.asarray(action))


# --- the arm as a Model Exchange FMU (tests/fmus/arm_me: the shipped table and equations) ------

def test_the_arm_as_model_exchange_gives_the_cs_arms_trajectories_natively_and_through_fmpy(tmp_path):
    """With the CS wrapper's 10 RK4 sub-steps and the wrap-and-clip at a time event every 0.05 s,
    the native ME vector host and fmpy's ME path both reproduce the shipped CS arm bit for bit; a
    learning run on the native ME arm gives the same agent as on the CS arm."""
    from fmu_builder import build_fmu
    from lspi.plants.fmi2_me_session import FmuModelExchangePlant
    from lspi.plants.native import NativeFmuModelExchangeVectorPlant

    me_fmu = build_fmu("arm_me", tmp_path, wrapper="me")
    inputs = list(arm.INPUTS)
    cs = NativeFmuVectorPlant(plants.path("two_link_arm"), inputs, ARM_OUTPUTS, ARM_STARTS)
    me = NativeFmuModelExchangeVectorPlant(me_fmu, inputs, ARM_OUTPUTS, ARM_STARTS, substeps=10)
    assert me.action_dim() == 2 and me.substeps == 10 and me.solver == "rk4"
    start = np.array([1.0, -2.0, -0.5, 3.0])
    with FmuModelExchangePlant(me_fmu, inputs=inputs, outputs=list(ARM_OUTPUTS), substeps=10) as fmpy_me:
        fmpy_me.reset(dict(zip(ARM_STARTS, start)))
        cs.set_state(start)
        me.set_state(start)
        for i in range(60):
            tau = np.array([2.0 * math.sin(i / 7.0), -1.3 * math.cos(i / 5.0)])
            expected = cs.step(tau)
            assert np.array_equal(me.step(tau), expected), i
            assert np.array_equal(fmpy_me.step(tau), expected), i
        assert me.events == 60 and fmpy_me.events == 60
    with pytest.raises(ValueError, match="action"):
        me.step(np.zeros(3))
    task = _core.TwoLinkArmTask(0.98)
    agents = []
    for sim in (cs, me):
        agent = lspi.VectorAolspi([1.0] * 4, action_low=task.action_low(), action_high=task.action_high(), seed=4)
        agent.learn(_core.VectorTaskEnvironment(task, sim), 2, 30)
        agents.append(agent)
    assert np.array_equal(agents[0].theta, agents[1].theta) and agents[0].dictionary_size > 1


# --- the arm as an FMI 3.0 co-simulation FMU (tests/fmus/arm_fmi3: the shipped table and equations) --

def test_the_arm_as_fmi3_gives_the_fmi2_arms_trajectories_natively_and_through_fmpy(tmp_path):
    """The FMI 3.0 wrapper integrates with the FMI 2.0 one's code, so the native FMI 3.0 vector host
    and fmpy's FMU3Slave path (FmuPlant with two Float64 inputs) both reproduce the shipped FMI 2.0
    arm bit for bit; a learning run on the FMI 3.0 arm gives the same agent as on the FMI 2.0 arm;
    bad actions and a declared input range are refused before the FMU."""
    from fmu_builder import ROOT, build_fmu
    from lspi.plants.native import NativeFmi3VectorPlant

    fmu3 = build_fmu("arm_fmi3", tmp_path, wrapper="fmi3")
    inputs = list(arm.INPUTS)
    cs = NativeFmuVectorPlant(plants.path("two_link_arm"), inputs, ARM_OUTPUTS, ARM_STARTS)
    v3 = NativeFmi3VectorPlant(fmu3, inputs, ARM_OUTPUTS, ARM_STARTS)
    assert v3.action_dim() == 2 and v3.fmi_version == "3.0" and list(v3.inputs) == inputs
    assert "NativeFmi3VectorPlant arm_fmi3 inputs=['tau1', 'tau2']" in repr(v3)
    start = np.array([1.0, -2.0, -0.5, 3.0])
    with FmuPlant(fmu3, inputs, list(ARM_OUTPUTS)) as fmpy3:
        fmpy3.reset(dict(zip(ARM_STARTS, start)))
        cs.set_state(start)
        v3.set_state(start)
        for i in range(60):
            tau = np.array([2.0 * math.sin(i / 7.0), -1.3 * math.cos(i / 5.0)])
            expected = cs.step(tau)
            assert np.array_equal(v3.step(tau), expected), i
            assert np.array_equal(fmpy3.step(tau), expected), i
    with pytest.raises(ValueError, match="action"):
        v3.step(np.zeros(3))
    with pytest.raises(ValueError, match="inputs"):
        NativeFmi3VectorPlant(fmu3, "tau1", ARM_OUTPUTS, ARM_STARTS)
    with pytest.raises(ValueError, match="tau2 \\(Float64\\)"):
        NativeFmi3VectorPlant(fmu3, ["tau1", "alpha1"], ARM_OUTPUTS, ARM_STARTS)
    task = _core.TwoLinkArmTask(0.98)
    agents = []
    for sim in (cs, v3):
        agent = lspi.VectorAolspi([1.0] * 4, action_low=task.action_low(), action_high=task.action_high(), seed=4)
        agent.learn(_core.VectorTaskEnvironment(task, sim), 2, 30)
        agents.append(agent)
    assert np.array_equal(agents[0].theta, agents[1].theta) and agents[0].dictionary_size > 1
    v3.close()
    # A declared range on tau2 (the same binary, another model description) is checked natively.
    text = (ROOT / "tests" / "fmus" / "arm_fmi3" / "modelDescription.xml").read_text(encoding="utf-8")
    tau2 = 'name="tau2" valueReference="18" causality="input" variability="continuous" unit="N.m" start="0"'
    assert tau2 in text
    bounded = tmp_path / "bounded.fmu"
    with zipfile.ZipFile(fmu3) as built, zipfile.ZipFile(bounded, "w") as out:
        for item in built.namelist():
            out.writestr(item, built.read(item) if item != "modelDescription.xml"
                         else text.replace(tau2, tau2 + ' min="-0.5" max="0.5"'))
    with NativeFmi3VectorPlant(bounded, inputs, ARM_OUTPUTS, ARM_STARTS) as limited:
        limited.set_state(start)
        limited.step(np.array([3.0, 0.5]))
        with pytest.raises(ValueError, match=r"input 'tau2'.*\[-0.5, 0.5\]|\[-0.5, 0.5\].*input 'tau2'"):
            limited.step(np.array([0.0, -0.75]))
