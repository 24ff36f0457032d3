"""Issue 12, Integer and Boolean inputs: a plant whose action input is an FMI 2.0 Integer
(tests/fmus/pendulum_integer_input: the shipped pendulum whose voltage is an Integer level) runs on
both hosts with whole-number actions and gives the Real-input plant's trajectories for the same
values bit for bit; a discrete agent whose actions are whole numbers learns the same through
either; an action that is not a whole number is refused with an error naming the input. A Boolean
input (tests/fmus/pendulum_switch: +u_max when true, -u_max when false) takes the actions 0 and 1
and gives the Real-input plant's bang-bang trajectories."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lspi
from lspi.plants import FmuPlant, PlantValueError, path
from lspi.tasks import PlantSpec, make_environment

from fmu_builder import build_fmu

VOLTAGES = (-3.0, 3.0, 0.0, 2.0, -5.0, 1.0)  # -5: saturated to -3 by the model


@pytest.fixture(scope="module")
def integer_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_fmu("pendulum_integer_input", tmp_path_factory.mktemp("integer_input"))


def _trajectory(env, start, steps: int = 200) -> np.ndarray:
    rows = [np.asarray(env.reset_to(np.asarray(start, dtype=float)))]
    for i in range(steps):
        state, *_ = env.step(VOLTAGES[(i // 20) % len(VOLTAGES)])
        rows.append(np.asarray(state))
    return np.array(rows)


def test_the_integer_input_pendulum_passes_fmpy_validate(integer_fmu: Path) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(integer_fmu)) == []


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_whole_number_actions_give_the_real_input_plants_trajectories(integer_fmu: Path, backend: str) -> None:
    shipped = make_environment("pendulum_swingup", backend=backend)
    levels = make_environment("pendulum_swingup", backend=backend, fmu=integer_fmu)
    for start in ([-math.pi, 0.0], [0.4, 3.0]):
        assert np.array_equal(_trajectory(levels, start), _trajectory(shipped, start))


def test_a_discrete_agent_learns_the_same_through_the_integer_input(integer_fmu: Path) -> None:
    results = []
    for fmu in (None, integer_fmu):
        env = make_environment("pendulum_swingup", fmu=fmu)
        agent = lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.0, 3.0], seed=2)
        agent.learn(env, 3, 100)
        results.append((np.asarray(agent.dictionary), np.asarray(agent.theta)))
    assert len(results[0][0]) > 1
    assert np.array_equal(results[0][0], results[1][0]) and np.array_equal(results[0][1], results[1][1])


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_an_agent_whose_actions_do_not_fit_the_integer_input_is_refused_up_front(integer_fmu: Path,
                                                                                 backend: str) -> None:
    env = make_environment("pendulum_swingup", backend=backend, fmu=integer_fmu)
    for agent in (lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=4),  # continuous
                  lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.5, 3.0], seed=2),  # not whole numbers
                  lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 2_000_000.0], seed=2)):  # beyond max
        with pytest.raises(ValueError, match=r"input 'u' is an Integer input with values in \[-1000000, 1000000\]"):
            agent.learn(env, 1, 5)
        assert agent.steps == 0  # refused before the first step
        with pytest.raises(ValueError, match="'u'"):
            agent.evaluate(env, np.zeros((1, 2)), 5)
    lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.0, 3.0], seed=2).learn(env, 1, 5)  # whole numbers: accepted


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_a_non_integral_action_is_refused_naming_the_input(integer_fmu: Path, backend: str) -> None:
    env = make_environment("pendulum_swingup", backend=backend, fmu=integer_fmu)
    env.reset_to(np.zeros(2))
    for bad in (0.5, 1e10, -3.000001):
        with pytest.raises(ValueError, match=r"Integer input.*u|u.*Integer input"):
            env.step(bad)
    state, *_ = env.step(2.0)  # still usable
    assert np.isfinite(state).all()


def test_fmu_plant_steps_an_integer_input_directly(integer_fmu: Path) -> None:
    with FmuPlant(integer_fmu, ["u"], ["alpha", "alpha_dot"]) as levels, \
            FmuPlant(path("dc_motor_pendulum"), ["u"], ["alpha", "alpha_dot"]) as shipped:
        for plant in (levels, shipped):
            plant.reset({"alpha0": 0.3, "alpha_dot0": -1.0})
        for i in range(60):
            u = VOLTAGES[(i // 10) % len(VOLTAGES)]
            assert np.array_equal(levels.step(u), shipped.step(u))
        with pytest.raises(PlantValueError, match="'u' is an Integer input"):
            levels.step(np.array([2.5]))


def test_an_integer_action_out_of_the_declared_range_is_refused_before_any_fmi_call(integer_fmu: Path) -> None:
    # the model description declares u in [-1000000, 1000000]; before, 2000000 reached
    # fmi2SetInteger, whose error ended the episode (and the message named fmi2SetReal)
    with FmuPlant(integer_fmu, ["u"], ["alpha", "alpha_dot"]) as plant:
        plant.reset({"alpha0": 0.3, "alpha_dot0": -1.0})
        for bad in (2_000_000.0, -1_000_001.0):
            with pytest.raises(PlantValueError, match=r"'u' is an Integer input with values in \[-1000000, 1000000\]"):
                plant.step(np.array([bad]))
        plant.step(np.array([1_000_000.0]))  # the edge is a value; the episode goes on, no reset needed


def test_the_int32_range_is_the_default_bounds_of_an_integer_input() -> None:
    from lspi.plants.integer_inputs import check_integral, integer_bounds

    class Undeclared:  # an Integer variable without min / max
        min = max = None

    bounds = [integer_bounds(Undeclared())]
    assert bounds == [(-2**31, 2**31 - 1)]
    check_integral("step", ["n"], ["Integer"], np.array([-2.0**31]), bounds)  # valid int32: accepted
    check_integral("step", ["n"], ["Integer"], np.array([2.0**31 - 1]), bounds)
    for bad in (2.0**31, -2.0**31 - 1):
        with pytest.raises(PlantValueError, match="'n'"):
            check_integral("step", ["n"], ["Integer"], np.array([bad]), bounds)


def test_declared_integer_bounds_that_are_not_integers_or_leave_no_value_are_refused() -> None:
    """Review of issue 12: the fmpy host refuses them by the variable's name, as the native host
    does at construction, instead of a raw float/int error or refusing every action later."""
    from lspi.plants.integer_inputs import integer_bounds

    class Declared:
        name = "u"

        def __init__(self, low, high, type_name="Integer"):
            self.min, self.max, self.type = low, high, type_name

    assert integer_bounds(Declared("-3", " 3 ")) == (-3, 3)
    assert integer_bounds(Declared(-3.0, 3.0)) == (-3, 3)  # already parsed as numbers
    for low, high in (("abc", "3"), ("-0x10", "16"), ("-inf", "3"), ("NaN", "3"), ("-2.5", "2.5"), ("-3", "1e400")):
        with pytest.raises(PlantValueError, match="variable 'u'.*not an integer"):
            integer_bounds(Declared(low, high))
    with pytest.raises(PlantValueError, match="variable 'u': takes no value"):
        integer_bounds(Declared("5", "2", "Integer"))
    # outside the type's whole range: refused as the schema (and the native host) refuse it
    for low, high, type_name in (("2147483648", None, "Int32"), ("-3", "7", "UInt8"), (None, "200", "Int8"),
                                 (None, "18446744073709551616", "UInt64"), ("-9223372036854775809", None, "Int64")):
        with pytest.raises(PlantValueError, match=f"variable 'u': its (min|max) .*outside the {type_name} range"):
            integer_bounds(Declared(low, high, type_name))
    assert integer_bounds(Declared("-9223372036854775808", "18", "Int64")) == (-2**53, 18)  # the type's edge: cut
    with pytest.raises(PlantValueError, match="not an integer"):  # XML's blanks only, as the native host
        integer_bounds(Declared("-3", "5\u00a0"))


def test_a_callable_reward_keeps_the_plants_up_front_action_check(integer_fmu: Path) -> None:
    spec = PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))
    task = lspi.tasks.declare_task(([-1.0, -1.0], [1.0, 1.0]), np.zeros((1, 2)), 50, state_weights=[1, 0.1],
                                   action_weight=0.1, allowed_box=([-10.0, -100.0], [10.0, 100.0]))
    env = lspi.tasks.fmu_environment(integer_fmu, spec, task, backend="native",
                                     reward=lambda s, a, n, t: -float(s @ s))
    agent = lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.5, 3.0], seed=2)
    with pytest.raises(ValueError, match="'u'"):
        agent.learn(env, 3, 50)
    assert agent.steps == 0  # refused before the first step, not at the step that reached 0.5


@pytest.fixture(scope="module")
def switch_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_fmu("pendulum_switch", tmp_path_factory.mktemp("switch"))


SWITCH = PlantSpec("", "u_positive", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))


def test_the_switch_pendulum_passes_fmpy_validate(switch_fmu: Path) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(switch_fmu)) == []


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_a_boolean_input_takes_zero_and_one_as_the_bang_bang_voltages(switch_fmu: Path, backend: str) -> None:
    shipped = make_environment("pendulum_swingup", backend=backend)
    switch = make_environment("pendulum_swingup", backend=backend, fmu=switch_fmu, spec=SWITCH)
    for env, low, high in ((switch, 0.0, 1.0), (shipped, -3.0, 3.0)):
        env.reset_to(np.array([-math.pi, 0.0]))
    for i in range(200):
        on = (i // 25) % 2 == 0
        a, *_ = switch.step(1.0 if on else 0.0)
        b, *_ = shipped.step(3.0 if on else -3.0)
        assert np.array_equal(a, b), i
    for bad in (0.5, 3.0, -1.0):
        with pytest.raises(ValueError, match="Boolean input"):
            switch.step(bad)


def _with_description(source: Path, out: Path, edit) -> Path:
    """A copy of the FMU ``source`` at ``out`` whose modelDescription.xml is ``edit(text)``."""
    import zipfile

    with zipfile.ZipFile(source) as original, zipfile.ZipFile(out, "w") as target:
        for item in original.infolist():
            data = original.read(item)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            target.writestr(item, data)
    return out


_INPUT = '<Integer start="0" min="-1000000" max="1000000"/>'


@pytest.fixture(scope="module")
def declared_type_fmu(integer_fmu: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The integer-input pendulum whose input takes its range from a declaredType (a SimpleType
    with min -3 and max 3) instead of declaring one itself."""
    def edit(text: str) -> str:
        assert _INPUT in text
        text = text.replace("</UnitDefinitions>", '</UnitDefinitions>\n  <TypeDefinitions><SimpleType '
                            'name="Level"><Integer min="-3" max="3"/></SimpleType></TypeDefinitions>')
        return text.replace(_INPUT, '<Integer declaredType="Level" start="0"/>')

    return _with_description(integer_fmu, tmp_path_factory.mktemp("declared_type") / "pendulum_declared_type.fmu", edit)


@pytest.mark.parametrize("backend", ["native", "fmpy"])
@pytest.mark.parametrize("literal", ["1.5", "1e1", "0x10", "inf", "", "- 3"])
def test_an_integer_bound_that_is_not_a_whole_number_literal_is_refused_by_both_hosts(
        integer_fmu: Path, tmp_path: Path, backend: str, literal: str) -> None:
    fmu = _with_description(integer_fmu, tmp_path / "bad_bound.fmu",
                            lambda text: text.replace(_INPUT, f'<Integer start="0" min="{literal}" max="10"/>'))
    # The native host names the variable and the attribute; fmpy's schema check the attribute and line.
    with pytest.raises((lspi._core.FmuError, lspi.plants.PlantError), match="'u' declares min" if backend == "native"
                       else "attribute 'min'"):
        env = make_environment("pendulum_swingup", backend=backend, fmu=fmu)
        lspi.Oklspi([0.5, 20.0, 3.0], actions=[0.0, 3.0], seed=2).learn(env, 1, 5)


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_an_integer_input_takes_the_range_of_its_declared_type(declared_type_fmu: Path, backend: str) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(declared_type_fmu)) == []
    env = make_environment("pendulum_swingup", backend=backend, fmu=declared_type_fmu)
    agent = lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 5.0], seed=2)
    with pytest.raises(ValueError, match=r"input 'u' is an Integer input with values in \[-3, 3\]"):
        agent.learn(env, 1, 5)
    assert agent.steps == 0
    lspi.Oklspi([0.5, 20.0, 3.0], actions=[-3.0, 0.0, 3.0], seed=2).learn(env, 1, 5)  # inside: accepted


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_collect_checks_the_actions_against_the_integer_input_before_the_first_step(integer_fmu: Path,
                                                                                     backend: str) -> None:
    env = make_environment("pendulum_swingup", backend=backend, fmu=integer_fmu)
    for kwargs in (dict(action_range=(-3.0, 3.0)), dict(actions=[-3.0, 0.5])):
        with pytest.raises(ValueError, match=rf"^{next(iter(kwargs))}: the FMU's input 'u' is an Integer input"):
            lspi.TransitionDataset.collect(env, transitions=10, **kwargs)
    agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=4)
    with pytest.raises(ValueError, match=r"input 'u' is an Integer input"):
        lspi.TransitionDataset.collect(env, policy=agent, transitions=10)
    data = lspi.TransitionDataset.collect(env, transitions=10, actions=[-3.0, 0.0, 3.0])  # whole numbers
    assert len(data) == 10 and set(np.unique(data.actions)) <= {-3.0, 0.0, 3.0}


_ALPHA0 = '<Real unit="rad" start="-3.14159265358979323846"/>'


@pytest.mark.parametrize("backend", ["native", "fmpy"])
@pytest.mark.parametrize("declared", ["own", "type"])
def test_both_hosts_refuse_a_start_value_outside_its_declared_range(integer_fmu: Path, tmp_path: Path,
                                                                    backend: str, declared: str) -> None:
    def edit(text: str) -> str:
        if declared == "own":
            return text.replace(_ALPHA0, '<Real unit="rad" start="-1" min="-2" max="2"/>')
        text = text.replace("</UnitDefinitions>", '</UnitDefinitions>\n  <TypeDefinitions><SimpleType '
                            'name="Angle"><Real min="-2" max="2"/></SimpleType></TypeDefinitions>')
        return text.replace(_ALPHA0, '<Real declaredType="Angle" unit="rad" start="-1"/>')

    fmu = _with_description(integer_fmu, tmp_path / "bounded_start.fmu", edit)
    env = make_environment("pendulum_swingup", backend=backend, fmu=fmu)
    assert np.allclose(env.reset_to(np.array([1.5, 0.0])), [1.5, 0.0])  # inside: accepted
    with pytest.raises(ValueError, match="alpha0"):
        env.reset_to(np.array([-3.0, 0.0]))
    assert np.allclose(env.reset_to(np.array([0.5, 1.0])), [0.5, 1.0])  # and the plant goes on


@pytest.mark.parametrize("backend", ["native", "fmpy"])
@pytest.mark.parametrize("types, input_type, message", [
    ('<SimpleType name="Level"><Real min="-3" max="3"/></SimpleType>', '<Integer declaredType="Level" start="0"/>',
     "declaredType 'Level'"),
    ('<SimpleType name="Level"><Integer min="-3" max="3"/></SimpleType>'
     '<SimpleType name="Level"><Integer min="-1" max="1"/></SimpleType>', '<Integer declaredType="Level" start="0"/>',
     "two .*called 'Level'"),
])
def test_both_hosts_refuse_a_declared_type_of_another_kind_or_defined_twice(
        integer_fmu: Path, tmp_path: Path, backend: str, types: str, input_type: str, message: str) -> None:
    fmu = _with_description(integer_fmu, tmp_path / "typed.fmu", lambda text: text.replace(
        "</UnitDefinitions>", f"</UnitDefinitions>\n  <TypeDefinitions>{types}</TypeDefinitions>").replace(
        _INPUT, input_type))
    with pytest.raises((lspi._core.FmuError, lspi.plants.PlantError), match=message):
        make_environment("pendulum_swingup", backend=backend, fmu=fmu)
