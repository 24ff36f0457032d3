"""Issue 12: a Real input's declared min and max are checked at step time, through fmpy
(lspi.plants.real_inputs) and on the native hosts (cpp/src/input_bounds.hpp). The test FMUs are the
project's pendulums (co-simulation in the start-value style, Model Exchange, FMI 3.0) with one line
of their model descriptions changed: the input u declares min="-2" max="2.5", on the variable or
through a declaredType. Oracle: the same binary without the range, which must step identically
wherever the bounded one accepts the value; a value outside is refused before the FMU is called,
so the next accepted step is again the plain one's."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import lspi
from lspi.plants import FmuPlant, PlantValueError
from lspi.tasks import PlantSpec, declare_task, fmu_environment, fmu_simulator

from fmu_builder import build_fmu

ROOT = Path(__file__).resolve().parents[2]
SPEC = PlantSpec("", "u", ("alpha", "alpha_dot"))  # the states' own start values set the initial state
FMI3_SPEC = PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))  # its start parameters
RANGE = 'min="-2" max="2.5"'
# (test FMU, wrapper, the element that declares u's start value)
STYLES = {"cs": ("pendulum_start_values", "cs"), "me": ("pendulum_me", "me"), "fmi3": ("pendulum_fmi3", "fmi3")}


def bounded_description(name: str, folder: Path, declared_type: bool = False) -> Path:
    """tests/fmus/NAME's model description with u's range added (FMI 2.0: on its <Real>; FMI 3.0:
    on its <Float64>), or, with ``declared_type``, on a SimpleType "Voltage" that u declares."""
    xml = (ROOT / "tests" / "fmus" / name / "modelDescription.xml").read_text(encoding="utf-8")
    at = xml.index('name="u"')
    start = xml.index('start="', at)
    end = xml.index('"', start + 7) + 1
    if declared_type:  # FMI 2.0 only: <Real declaredType="Voltage" .../> and the type before LogCategories
        element = xml.rindex("<Real", 0, end)
        xml = xml[:element] + '<Real declaredType="Voltage"' + xml[element + 5:]
        xml = xml.replace("  <LogCategories>", f'  <TypeDefinitions>\n    <SimpleType name="Voltage">\n'
                          f'      <Real unit="V" {RANGE}/>\n    </SimpleType>\n  </TypeDefinitions>\n'
                          "  <LogCategories>", 1)
    else:
        xml = xml[:end] + " " + RANGE + xml[end:]
    out = folder / f"{name}{'_typed' if declared_type else ''}.xml"
    out.write_text(xml, encoding="utf-8")
    return out


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """{style: (plain FMU, bounded FMU)}, and "typed": the co-simulation one bounded by its declaredType."""
    built = {}
    for style, (name, wrapper) in STYLES.items():
        folder = tmp_path_factory.mktemp(style)
        built[style] = (build_fmu(name, folder / "plain", wrapper),
                        build_fmu(name, folder / "bounded", wrapper,
                                  model_description=bounded_description(name, folder)))
    folder = tmp_path_factory.mktemp("typed")
    built["typed"] = (built["cs"][0], build_fmu("pendulum_start_values", folder, "cs",
                                                model_description=bounded_description("pendulum_start_values",
                                                                                      folder, True)))
    return built


def test_the_bounded_fmus_pass_fmpy_validate(fmus):
    from fmpy.validation import validate_fmu

    for style in ("cs", "me", "fmi3", "typed"):
        assert validate_fmu(str(fmus[style][1])) == [], style


@pytest.mark.parametrize("backend", ["fmpy", "native"])
@pytest.mark.parametrize("style", ["cs", "me", "fmi3", "typed"])
def test_an_input_outside_its_declared_range_is_refused_before_the_fmu(fmus, style, backend):
    plain_fmu, bounded_fmu = fmus[style]
    spec = FMI3_SPEC if style == "fmi3" else SPEC
    plain = fmu_simulator(plain_fmu, spec, backend)
    bounded = fmu_simulator(bounded_fmu, spec, backend)
    start = np.array([0.3, -1.0])
    plain.set_state(start)
    bounded.set_state(start)
    for u in (2.5, -2.0, 0.7, 2.5):  # the bounds belong to the range
        assert np.array_equal(bounded.step(u), plain.step(u)), u
    before = plain.step(0.0)
    assert np.array_equal(bounded.step(0.0), before)
    for u in (2.6, -2.0000001, 1e300):
        with pytest.raises(ValueError) as refused:
            bounded.step(u)
        message = str(refused.value)
        assert "'u'" in message and "[-2, 2.5]" in message and re.search(r"2\.6|2\.00000|1e\+300|e\+300", message)
        assert "pendulum" in message  # the FMU, by its file (fmpy) or its model name (native)
        if backend == "fmpy":
            assert isinstance(refused.value, PlantValueError)
    # nothing reached the FMU: the next step continues the plain trajectory
    for u in (1.0, -2.0):
        assert np.array_equal(bounded.step(u), plain.step(u))
    plain.step(2.6)  # no declared range: taken, as before (the paper's saturation is inside the model)


def test_fmu_plant_names_the_time_and_keeps_it(fmus):
    with FmuPlant(fmus["cs"][1], inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        plant.reset()
        plant.step(1.0)
        t = plant.time
        with pytest.raises(PlantValueError, match=r"pendulum_start_values\.fmu: step\(u\) at t = 0\.005 s: input 'u' "
                                                  r"is -3\.0, outside its declared range \[-2, 2\.5\]"):
            plant.step(-3.0)
        assert plant.time == t
        plant.step(-2.0)
        assert math.isclose(plant.time, 2 * t)


# min > max, and (found in review) ranges with no finite value, which were not checked at all.
@pytest.mark.parametrize("declared", ['min="1" max="-1"', 'max="-INF"', 'min="INF"', 'min="INF" max="INF"'])
def test_a_declared_range_that_takes_no_value_is_refused_at_construction(fmus, tmp_path, declared):
    xml = bounded_description("pendulum_start_values", tmp_path).read_text(encoding="utf-8")
    broken = tmp_path / "empty.xml"
    broken.write_text(xml.replace(RANGE, declared), encoding="utf-8")
    fmu = build_fmu("pendulum_start_values", tmp_path / "empty", model_description=broken)
    with pytest.raises(PlantValueError, match="'u' takes no (finite )?value"):
        FmuPlant(fmu, inputs=["u"], outputs=["alpha", "alpha_dot"])
    with pytest.raises(Exception, match="'u' takes no (finite )?value"):
        fmu_simulator(fmu, SPEC, "native")


def test_a_hexadecimal_bound_is_refused_by_both_hosts(tmp_path):
    # strtod read "0x10" as 16 where fmpy refuses the model description (found in review): the
    # native host now parses bounds as xs:double, in every locale (std::from_chars).
    xml = bounded_description("pendulum_start_values", tmp_path).read_text(encoding="utf-8")
    hexadecimal = tmp_path / "hex.xml"
    hexadecimal.write_text(xml.replace(RANGE, 'min="-2" max="0x10"'), encoding="utf-8")
    fmu = build_fmu("pendulum_start_values", tmp_path / "hex", model_description=hexadecimal)
    with pytest.raises(Exception):
        FmuPlant(fmu, inputs=["u"], outputs=["alpha", "alpha_dot"])
    with pytest.raises(Exception, match=r'max="0x10", which is not a number'):
        fmu_simulator(fmu, SPEC, "native")


@pytest.mark.parametrize("backend", ["fmpy", "native"])
def test_an_agent_whose_action_range_is_wider_than_the_input_is_refused_up_front(fmus, backend):
    task = declare_task(([-0.3, -1.0], [0.3, 1.0]), [[0.2, 0.0]], 20, state_weights=[1.0, 0.01])
    env = fmu_environment(fmus["cs"][1], SPEC, task, backend)
    wide = lspi.Aolspi([0.05, 0.5], action_range=(-3.0, 3.0), seed=1)
    with pytest.raises(ValueError, match=r"input 'u' declares the range \[-2, 2\.5\].*\[-3, 3\]"):
        wide.learn(env, 1, 5)
    discrete = lspi.Oklspi([0.1, 0.5, 2.0], actions=[-2.0, 0.0, 3.0], seed=1)
    with pytest.raises(ValueError, match=r"\[-2, 3\], wider"):
        discrete.learn(env, 1, 5)
    fits = lspi.Aolspi([0.05, 0.5], action_range=(-2.0, 2.5), seed=1)
    assert len(fits.learn(env, 2, 10).history) == 2
    # the plain FMU declares no range: the agent's range is its own business
    plain_env = fmu_environment(fmus["cs"][0], SPEC, task, backend)
    assert len(lspi.Aolspi([0.05, 0.5], action_range=(-3.0, 3.0), seed=1).learn(plain_env, 1, 5).history) == 1


def arm_with_torque_range(folder: Path, attributes: str) -> Path:
    """The shipped two-link arm with ``attributes`` (a min and max) on its input tau1."""
    import zipfile

    source = lspi.plants.path("two_link_arm")
    target = folder / "two_link_arm.fmu"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                xml = data.decode("utf-8")
                at = xml.index('name="tau1"')
                end = xml.index('"', xml.index('start="', at) + 7) + 1
                data = (xml[:end] + " " + attributes + xml[end:]).encode("utf-8")
            zout.writestr(item, data)
    return target


@pytest.mark.parametrize("backend", ["fmpy", "native"])
def test_a_task_whose_action_box_is_wider_than_the_inputs_range_is_refused_when_it_is_made(tmp_path, backend):
    from lspi.two_link_arm import make_arm_environment

    narrow = arm_with_torque_range(tmp_path, 'min="-1" max="1"')  # the task drives tau1 in [-1.5, 1.5]
    with pytest.raises(PlantValueError, match=r"two_link_arm\.fmu: the arm task's action box gives the input "
                                              r"'tau1' the range \[-1\.5, 1\.5\], wider than its declared range "
                                              r"\[-1, 1\]"):
        make_arm_environment(backend, fmu=narrow)
    (tmp_path / "wide").mkdir()
    wide = arm_with_torque_range(tmp_path / "wide", 'min="-2" max="2"')
    env = make_arm_environment(backend, fmu=wide)
    env.reset_to(np.zeros(4))
    env.step(np.array([1.5, -1.0]))  # the task's box fits inside the declared range


def test_a_vector_agent_wider_than_a_native_vector_plants_input_is_refused_before_the_first_trial(tmp_path):
    # A hand-built _core.VectorTaskEnvironment on a native several-input host: learn and evaluate
    # refuse the agent's box up front (found in review: the first trial failed mid-way at the
    # first torque outside the declared range).
    from lspi import _core
    from lspi.plants.native import ARM_OUTPUTS, ARM_STARTS, NativeFmuVectorPlant
    from lspi.vector_agents import VectorAolspi

    narrow = arm_with_torque_range(tmp_path, 'min="-1" max="1"')
    task = _core.TwoLinkArmTask(0.98)
    with NativeFmuVectorPlant(narrow, ("tau1", "tau2"), ARM_OUTPUTS, ARM_STARTS) as sim:
        env = _core.VectorTaskEnvironment(task, sim)
        wide = VectorAolspi([1.0] * 4, action_low=task.action_low(), action_high=task.action_high(), seed=4)
        with pytest.raises(ValueError, match=r"agent.*\[-1, 1\] for the input 'tau1'.*got \[-1\.5, 1\.5\]"):
            wide.learn(env, 2, 10)
        assert wide.history == [] and wide.steps == 0
        with pytest.raises(ValueError, match="'tau1'"):
            wide.evaluate(env, np.zeros((1, 4)), 5)
        with pytest.raises(ValueError, match="action_low"):
            env.check_action_box(np.zeros(3), np.zeros(3))
        inside = VectorAolspi([1.0] * 4, action_low=[-1.0, -1.0], action_high=[1.0, 1.0], seed=4)
        assert len(inside.learn(env, 1, 10).history) == 1
