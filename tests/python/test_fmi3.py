"""Issue 12, FMI 3.0 co-simulation: tests/fmus/pendulum_fmi3 (the shipped pendulum's variables and
equations, built with plants/common/fmi3_cosim.c) passes fmpy validate, opens transparently through
fmpy (lspi.plants.FmuPlant, the Fmi3Session) and the native host (lspi._core.Fmi3Simulator), and
gives the FMI 2.0 pendulum's trajectories and learning bit for bit (both wrappers integrate with
plants/common/plant_integrate.h). What neither path supports is refused with a clear error."""

from __future__ import annotations

import ctypes
import math
import pathlib
import zipfile
from typing import Callable

import numpy as np
import pytest

import lspi
from lspi import _core, plants
from lspi.plants import FmuPlant, PlantError, PlantValueError
from lspi.plants.native import NativeFmi3Plant, NativeFmuPlant, native_simulator
from lspi.tasks import make_environment

from fmu_builder import build_fmu

NAMES = ("u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"))


@pytest.fixture(scope="module")
def fmi3_fmu(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    return build_fmu("pendulum_fmi3", tmp_path_factory.mktemp("fmus"), wrapper="fmi3")


def doctored(fmu: pathlib.Path, folder: pathlib.Path, edit: Callable[[str], str]) -> pathlib.Path:
    """A copy of ``fmu`` whose modelDescription.xml is ``edit``-ed (the binary kept)."""
    out = folder / fmu.name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                edited = edit(data.decode("utf-8"))
                assert edited != data.decode("utf-8"), "the edit changed nothing"
                data = edited.encode("utf-8")
            dst.writestr(item, data)
    return out


def trajectory(env, start, steps=200):
    state = env.reset_to(np.asarray(start, dtype=float))
    states = [np.asarray(state)]
    for i in range(steps):
        state, *_ = env.step(4.0 * math.sin(0.03 * i))  # saturates at both ends
        states.append(np.asarray(state))
    return np.array(states)


def test_the_fmi3_pendulum_passes_fmpy_validate(fmi3_fmu: pathlib.Path) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmi3_fmu)) == []
    assert fmpy_version(fmi3_fmu) == "3.0"


def fmpy_version(fmu: pathlib.Path) -> str:
    import fmpy

    return fmpy.read_model_description(str(fmu)).fmiVersion


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_fmi3_trajectories_equal_the_fmi2_pendulums_bit_for_bit(fmi3_fmu: pathlib.Path, backend: str) -> None:
    fmi2 = make_environment("pendulum_swingup", backend=backend)
    fmi3 = make_environment("pendulum_swingup", backend=backend, fmu=fmi3_fmu)
    for start in ([-math.pi, 0.0], [0.3, -20.0], [3.0, 40.0]):
        a, b = trajectory(fmi3, start), trajectory(fmi2, start)
        assert np.array_equal(a, b)
        assert not np.array_equal(a[0], a[-1])  # it moves


def test_the_native_and_fmpy_paths_agree_on_the_fmi3_fmu(fmi3_fmu: pathlib.Path) -> None:
    with native_simulator(fmi3_fmu, *NAMES) as native, FmuPlant(fmi3_fmu, ["u"], ["alpha", "alpha_dot"]) as plant:
        assert isinstance(native, NativeFmi3Plant) and native.fmi_version == "3.0"
        native.set_state([0.5, -1.0])
        plant.reset({"alpha0": 0.5, "alpha_dot0": -1.0})
        for i in range(300):
            u = 3.0 * math.cos(0.02 * i)
            assert np.array_equal(native.step(u), plant.step(u))
        assert plant.time == pytest.approx(300 * 0.005, abs=1e-12)
        assert plant.get("n_substeps") == 1.0  # Int32, read with fmi3GetInt32
        assert plant.get("time") == pytest.approx(plant.time, abs=1e-12)  # the independent variable


def test_sub_steps_and_parameters_reach_the_fmi3_fmu_as_the_fmi2_one(fmi3_fmu: pathlib.Path) -> None:
    outs = []
    for fmu in (fmi3_fmu, plants.path("dc_motor_pendulum")):
        with FmuPlant(fmu, parameters={"n_substeps": 7, "R": 12.0}) as plant:
            plant.reset({"alpha0": 1.0})
            outs.append(np.array([plant.step(2.0) for _ in range(100)]))
    assert np.array_equal(outs[0], outs[1])
    with FmuPlant(plants.path("dc_motor_pendulum")) as plain:
        plain.reset({"alpha0": 1.0})
        assert not np.array_equal(np.array([plain.step(2.0) for _ in range(100)]), outs[1])
    # the native hosts take the Int32 (FMI 2.0: Integer) n_substeps as well, with the same result
    native = []
    for fmu in (fmi3_fmu, plants.path("dc_motor_pendulum")):
        with native_simulator(fmu, *NAMES, parameters={"n_substeps": 7, "R": 12.0}) as sim:
            sim.set_state([1.0, 0.0])
            native.append(np.array([sim.step(2.0) for _ in range(100)]))
    assert np.array_equal(native[0], native[1])
    assert np.array_equal(native[0], outs[0])
    with pytest.raises(ValueError, match=r"whole number in \[1, 1000000\].*Int32 parameter n_substeps"):
        native_simulator(fmi3_fmu, *NAMES, parameters={"n_substeps": 2.5})


def test_aolspi_learns_the_same_on_the_fmi3_pendulum(fmi3_fmu: pathlib.Path) -> None:
    results = []
    for env in (make_environment("pendulum_swingup"), make_environment("pendulum_swingup", fmu=fmi3_fmu),
                make_environment("pendulum_swingup", backend="fmpy", fmu=fmi3_fmu)):
        agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=5, solver="sherman-morrison")
        agent.learn(env, 4, 150)
        results.append((np.asarray(agent.dictionary), np.asarray(agent.theta)))
    assert len(results[0][0]) > 3
    for dictionary, theta in results[1:]:
        assert np.array_equal(dictionary, results[0][0]) and np.array_equal(theta, results[0][1])


def test_an_fmi2_fmu_given_to_the_fmi3_host_is_refused_naming_it(tmp_path: pathlib.Path) -> None:
    import fmpy

    fmpy.extract(str(plants.path("dc_motor_pendulum")), str(tmp_path))
    with pytest.raises(_core.FmuError, match=r"Fmi3Simulator cannot run it: .*fmiVersion is '2.0', expected FMI 3.0"):
        _core.Fmi3Simulator(str(tmp_path), *NAMES)
    # the dispatching entry points pick the right host instead
    with native_simulator(plants.path("dc_motor_pendulum"), *NAMES) as sim:
        assert isinstance(sim, NativeFmuPlant) and sim.fmi_version == "2.0"


ARRAY = ('description="Simulation time"/>', 'description="Simulation time"/>\n    <Float64 name="gains" '
         'valueReference="16" causality="parameter" variability="tunable" start="1 2"><Dimension start="2"/></Float64>')
CLOCK = ('description="Simulation time"/>', 'description="Simulation time"/>\n    <Clock name="tick" '
         'valueReference="16" causality="input" intervalVariability="triggered"/>')


@pytest.mark.parametrize("edit, native_message, fmpy_message", [
    (ARRAY, r"'gains' is an array .*arrays are not supported", r"'gains' is an array .*arrays are not supported"),
    (CLOCK, r"'tick' is a Clock: FMI 3.0 clocks are not supported", r"'tick' is a Clock: FMI 3.0 clocks"),
], ids=["array", "clock"])
def test_arrays_and_clocks_are_refused_naming_the_variable(fmi3_fmu, tmp_path, edit, native_message, fmpy_message):
    fmu = doctored(fmi3_fmu, tmp_path, lambda xml: xml.replace(*edit))
    with pytest.raises(_core.FmuError, match=native_message):
        native_simulator(fmu, *NAMES)
    with pytest.raises(PlantError, match=fmpy_message):
        FmuPlant(fmu, validate=False)


def test_model_exchange_only_is_refused_by_both_paths(fmi3_fmu, tmp_path):
    fmu = doctored(fmi3_fmu, tmp_path, lambda xml: xml.replace("<CoSimulation\n", "<ModelExchange\n"))
    with pytest.raises(_core.FmuError, match=r"no CoSimulation element \(the FMU is Model Exchange only\)"):
        native_simulator(fmu, *NAMES)
    with pytest.raises(PlantError, match="offers Model Exchange only; FmuPlant needs an FMI 3.0 Co-Simulation FMU"):
        FmuPlant(fmu, validate=False)


def test_wrong_names_are_value_errors_naming_the_variable(fmi3_fmu: pathlib.Path) -> None:
    with pytest.raises(ValueError, match=r"there is no variable 'v' \(such inputs: u \(Float64\)\)"):
        native_simulator(fmi3_fmu, "v", NAMES[1], NAMES[2])
    with pytest.raises(ValueError, match=r"'n_substeps' is of type Int32"):
        native_simulator(fmi3_fmu, "u", NAMES[1], ("alpha0", "n_substeps"))
    with pytest.raises(ValueError, match=r"'alpha' has causality output and initial=\"calculated\""):
        native_simulator(fmi3_fmu, "u", NAMES[1], NAMES[1])
    with pytest.raises(PlantValueError, match="no variable named 'v'"):
        FmuPlant(fmi3_fmu, inputs=["v"])
    with FmuPlant(fmi3_fmu) as plant:
        with pytest.raises(PlantValueError, match=r"'n_substeps' is an Int32 parameter: expected an integral value, got 2.5"):
            plant.reset({"n_substeps": 2.5})
        with pytest.raises(PlantValueError, match=r"variable 'time' has causality 'independent'"):
            plant.reset({"time": 1.0})


def test_an_fmu_error_through_fmpy_names_the_fmi3_call_and_the_time(fmi3_fmu: pathlib.Path) -> None:
    with FmuPlant(fmi3_fmu) as plant:
        plant.reset()
        plant.step(0.0)
        # below the harness's own range check, the FMU's: R > 0
        with pytest.raises(PlantError, match=r"fmi3SetFloat64 returned error at t = 0.005 s.*outside its range"):
            plant._set_values({"R": -1.0})
        with pytest.raises(PlantError, match="call reset"):
            plant.step(0.0)
        plant.reset()
        plant._time = 1.0  # a host that lost track of time: fmi3DoStep refuses the step
        with pytest.raises(PlantError, match=r"fmi3DoStep returned error at t = 1 s.*differs from the FMU's time"):
            plant.step(0.0)
        np.testing.assert_array_equal(plant.reset({"alpha0": 0.25}), [0.25, 0.0])


# --------------------------------------------------------------------------------------------
# the FMI 3.0 wrapper itself (plants/common/fmi3_cosim.c), through its C API


LOG = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class Raw3:
    """The FMI 3.0 pendulum's library called directly, with a logger that keeps the messages."""

    def __init__(self, fmu: pathlib.Path, folder: pathlib.Path) -> None:
        import fmpy

        fmpy.extract(str(fmu), str(folder))
        self.lib = ctypes.CDLL(str(folder / "binaries" / fmpy.platform_tuple / "pendulum_fmi3.so"))
        self.messages: list = []
        self.log = LOG(lambda env, status, category, message: self.messages.append(message.decode()))
        self.lib.fmi3InstantiateCoSimulation.restype = ctypes.c_void_p
        self.lib.fmi3InstantiateModelExchange.restype = ctypes.c_void_p
        self.token = b"{5b0e7c3a-2f41-4d9e-8c6a-91f3a7d2e604}"
        self.instance = self.instantiate()
        assert self.instance

    def instantiate(self, token: bytes | None = None, event_mode: bool = False) -> int:
        return self.lib.fmi3InstantiateCoSimulation(
            b"raw", token or self.token, None, ctypes.c_bool(False), ctypes.c_bool(False), ctypes.c_bool(event_mode),
            ctypes.c_bool(False), None, ctypes.c_size_t(0), None, self.log, None)

    def __call__(self, name: str, *args: object) -> int:
        return int(getattr(self.lib, name)(ctypes.c_void_p(self.instance), *args))

    def float64(self, name: str, vrs: list, values: list, n_values: int | None = None) -> int:
        vr = (ctypes.c_uint32 * len(vrs))(*vrs)
        buf = (ctypes.c_double * max(len(values), 1))(*values)
        self.buf = buf
        return self(name, vr, ctypes.c_size_t(len(vrs)), buf,
                    ctypes.c_size_t(len(vrs) if n_values is None else n_values))

    def init(self) -> None:
        assert self("fmi3EnterInitializationMode", ctypes.c_bool(False), ctypes.c_double(0.0),
                    ctypes.c_double(0.0), ctypes.c_bool(False), ctypes.c_double(0.0)) == 0
        assert self("fmi3ExitInitializationMode") == 0

    def do_step(self, t: float, h: float) -> tuple:
        flags = [ctypes.c_bool(True) for _ in range(3)]
        last = ctypes.c_double(-1.0)
        status = self("fmi3DoStep", ctypes.c_double(t), ctypes.c_double(h), ctypes.c_bool(True),
                      *(ctypes.byref(f) for f in flags), ctypes.byref(last))
        return status, [f.value for f in flags], last.value

    def close(self) -> None:
        self.lib.fmi3FreeInstance(ctypes.c_void_p(self.instance))


@pytest.fixture
def raw3(fmi3_fmu: pathlib.Path, tmp_path: pathlib.Path):
    raw = Raw3(fmi3_fmu, tmp_path)
    yield raw
    raw.close()


def test_raw_fmi3_step_out_arguments_and_time(raw3: Raw3) -> None:
    raw3.lib.fmi3GetVersion.restype = ctypes.c_char_p
    assert raw3.lib.fmi3GetVersion() == b"3.0"
    raw3.init()
    status, flags, last = raw3.do_step(0.0, 0.005)
    assert status == 0 and flags == [False, False, False] and last == 0.005
    assert raw3.float64("fmi3GetFloat64", [15], [0.0]) == 0 and raw3.buf[0] == 0.005  # time
    assert raw3.float64("fmi3SetFloat64", [15], [1.0]) == 3  # the independent variable is read-only
    assert "independent variable time" in raw3.messages[-1]


def test_raw_fmi3_state_machine_and_argument_checks(raw3: Raw3) -> None:
    status, _, _ = raw3.do_step(0.0, 0.005)
    assert status == 3 and "fmi3DoStep: not allowed in state 'instantiated'" in raw3.messages[-1]
    assert raw3("fmi3Reset") == 0
    assert raw3.float64("fmi3SetFloat64", [9, 10], [1.0, 2.0], n_values=3) == 3  # arrays: nValues != nvr
    assert "nValues (3) differs from nValueReferences (2)" in raw3.messages[-1]
    assert raw3("fmi3Reset") == 0
    assert raw3.float64("fmi3SetFloat64", [14], [2.0]) == 3  # n_substeps is Int32
    assert "'n_substeps') has type Int32, not Float64" in raw3.messages[-1]
    assert raw3("fmi3Reset") == 0
    assert raw3.float64("fmi3SetFloat64", [12], [2.0]) == 3  # an output
    assert "is an output and cannot be set" in raw3.messages[-1]
    assert raw3("fmi3Reset") == 0
    raw3.init()
    assert raw3.float64("fmi3SetFloat64", [9], [2.0]) == 3  # a fixed parameter after initialization
    assert "'alpha0' is a fixed parameter" in raw3.messages[-1]
    assert raw3("fmi3EnterEventMode") == 3
    assert "not supported by this FMU (hasEventMode=\"false\")" in raw3.messages[-1]


def test_raw_fmi3_instantiation_refusals(raw3: Raw3) -> None:
    assert not raw3.instantiate(token=b"{wrong}")
    assert "instantiationToken '{wrong}' does not match" in raw3.messages[-1]
    assert not raw3.instantiate(event_mode=True)
    assert "has no event mode" in raw3.messages[-1]
    assert not raw3.lib.fmi3InstantiateModelExchange(b"me", raw3.token, None, ctypes.c_bool(False),
                                                     ctypes.c_bool(False), None, raw3.log)
    assert "is a Co-Simulation FMU only" in raw3.messages[-1]


FAKE_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="fake" instantiationToken="{fake}">
  <CoSimulation modelIdentifier="fake_fmu3"/>
  <DefaultExperiment stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="u" valueReference="0" causality="input" start="0"/>
    <Float64 name="x" valueReference="1" causality="output"/>
    <Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="outcome" valueReference="3" causality="parameter" variability="tunable" start="0"/>
  </ModelVariables>
</fmiModelDescription>
"""


def test_fmpy_path_refuses_a_step_that_terminates_or_returns_early(tmp_path: pathlib.Path) -> None:
    # tests/cpp/fake_fmu3.c: fmi3DoStep sets terminateSimulation (outcome 1) or earlyReturn (2) on request
    import shutil
    import subprocess

    import fmpy

    root = pathlib.Path(__file__).resolve().parents[2]
    compiler = shutil.which("cc") or shutil.which("gcc")
    assert compiler, "no C compiler"
    binary = tmp_path / "fake_fmu3.so"
    subprocess.run([compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden",
                    str(root / "tests" / "cpp" / "fake_fmu3.c"), "-o", str(binary)], check=True)
    fmu = tmp_path / "fake_fmu3.fmu"
    with zipfile.ZipFile(fmu, "w") as archive:
        archive.writestr("modelDescription.xml", FAKE_XML)
        archive.write(binary, f"binaries/{fmpy.platform_tuple}/fake_fmu3.so")
    with FmuPlant(fmu, validate=False) as plant:
        np.testing.assert_array_equal(plant.step(2.0), [1.0])  # x' = u over 0.5 s
        plant.set_parameters({"outcome": 1.0})
        with pytest.raises(PlantError, match=r"fmi3DoStep returned error at t = 0.5 s \(step size 0.5 s; the FMU "
                                             r"asked to terminate the simulation \(terminateSimulation\)\)"):
            plant.step(2.0)
        plant.set_parameters({"outcome": 2.0})
        plant.reset()
        with pytest.raises(PlantError, match=r"returned early, at t = 0.25 s \(earlyReturn\)"):
            plant.step(2.0)
        plant.set_parameters({"outcome": 0.0})
        np.testing.assert_array_equal(plant.reset({"x0": 3.0}), [3.0])
        np.testing.assert_array_equal(plant.step(-2.0), [2.0])


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_model_exchange_of_an_fmi3_fmu_is_a_clear_value_error(fmi3_fmu, backend):
    from lspi.tasks import PlantSpec, fmu_simulator

    spec = PlantSpec("", NAMES[0], NAMES[1], NAMES[2])
    with pytest.raises(ValueError, match=r"interface='me': .* FMI 3\.0 FMU, and FMI 3\.0 Model Exchange is not supported"):
        fmu_simulator(fmi3_fmu, spec, backend, interface="me")
    with pytest.raises(ValueError, match="FMI 3.0 Model Exchange is not supported"):
        native_simulator(fmi3_fmu, *NAMES, interface="me")
    with pytest.raises(ValueError, match="substeps: only for a Model Exchange FMU"):
        fmu_simulator(fmi3_fmu, spec, backend, substeps=2)
    sim = fmu_simulator(fmi3_fmu, spec, backend, interface="cs")  # co-simulation, as with interface=None
    assert type(sim).__name__ == ("NativeFmi3Plant" if backend == "native" else "FmuPlantSimulator")


def _fake_fmu3(tmp_path: pathlib.Path, xml: "str | bytes" = FAKE_XML) -> pathlib.Path:
    """tests/cpp/fake_fmu3.c (x' = u) with the model description ``xml``, extracted."""
    import shutil
    import subprocess

    import fmpy

    root = pathlib.Path(__file__).resolve().parents[2]
    folder = tmp_path / "fake3"
    binary = folder / "binaries" / fmpy.platform_tuple / "fake_fmu3.so"
    binary.parent.mkdir(parents=True)
    compiler = shutil.which("cc") or shutil.which("gcc")
    assert compiler, "no C compiler"
    subprocess.run([compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden",
                    str(root / "tests" / "cpp" / "fake_fmu3.c"), "-o", str(binary)], check=True)
    (folder / "modelDescription.xml").write_bytes(xml.encode("utf-8") if isinstance(xml, str) else xml)
    return folder


def test_the_native_fmi3_host_refuses_non_finite_outputs(tmp_path: pathlib.Path) -> None:
    """The review: the FMI 2.0 hosts refused NaN or inf outputs, the FMI 3.0 one passed them on."""
    from lspi import _core

    sim = _core.Fmi3Simulator(str(_fake_fmu3(tmp_path)), "u", ["x"], ["x0"], 0.5)
    sim.set_state(np.array([1.7e308]))
    with pytest.raises(_core.FmuError, match=r"fmi3GetFloat64 gave x = inf at t = 0.5 s \(outputs must be finite\)"):
        sim.step(1e308)  # x + 0.5 * 1e308 overflows
    with pytest.raises(_core.FmuError, match="call set_state first"):
        sim.step(0.0)  # the episode is over
    sim.set_state(np.array([1.0]))
    np.testing.assert_array_equal(sim.step(2.0), [2.0])


@pytest.mark.parametrize("change,message", [
    (('name="x" valueReference="1"', 'name="x" valueReference="0"'), "'u' and 'x' have the same valueReference 0"),
    (('modelIdentifier="fake_fmu3"', 'modelIdentifier="../../fake_fmu3"'), "is not a C identifier"),
    (('modelName="fake"', 'modelName="fa\udcffke"'), "not valid UTF-8"),
])
def test_malformed_fmi3_descriptions_are_refused_clearly(tmp_path: pathlib.Path, change, message) -> None:
    """The review: duplicate value references (FMI 3.0 forbids them) read the wrong variable; a
    modelIdentifier with a path loaded a library from outside the FMU; invalid UTF-8 escaped as a
    UnicodeDecodeError."""
    from lspi import _core

    xml = FAKE_XML.replace(*change).encode("utf-8", "surrogateescape")
    with pytest.raises((_core.FmuError, ValueError), match=message):
        _core.Fmi3Simulator(str(_fake_fmu3(tmp_path, xml)), "u", ["x"], ["x0"], 0.5)


INTEGER_TYPES = {"Int8": (-128, 127), "UInt8": (0, 255), "Int16": (-32768, 32767), "UInt16": (0, 65535),
                 "Int32": (-2**31, 2**31 - 1), "UInt32": (0, 2**32 - 1), "Int64": (-2**53, 2**53), "UInt64": (0, 2**53)}


def test_every_integer_type_takes_the_whole_numbers_of_its_range_on_both_hosts(tmp_path: pathlib.Path) -> None:
    # tests/cpp/fake_fmu3.c stores an integer input as a double into u and integrates x' = u over the
    # 0.5 s step, so x = 0.5 u shows which value reached the FMU through the type's setter. The
    # type's range is the default (64-bit ones cut to [-2^53, 2^53]); the C++ test does the same.
    import fmpy

    folder = _fake_fmu3(tmp_path)
    binary = folder / "binaries" / fmpy.platform_tuple / "fake_fmu3.so"
    for type_name, (low, high) in INTEGER_TYPES.items():
        xml = FAKE_XML.replace('<Float64 name="u" valueReference="0" causality="input" start="0"/>',
                               f'<{type_name} name="u" valueReference="0" causality="input" variability="discrete" '
                               'start="0"/>')
        fmu = tmp_path / f"fake_{type_name}.fmu"
        with zipfile.ZipFile(fmu, "w") as archive:
            archive.writestr("modelDescription.xml", xml)
            archive.write(binary, f"binaries/{fmpy.platform_tuple}/fake_fmu3.so")
        with FmuPlant(fmu, ["u"], ["x"], validate=False) as plant, \
                native_simulator(fmu, "u", ["x"], ["x0"]) as sim:
            for u in (low, high):
                plant.reset()
                sim.set_state(np.zeros(1))
                assert plant.step(float(u))[0] == 0.5 * u == sim.step(float(u))[0], (type_name, u)
            for bad in (low - 2, high + 2, 0.5):
                with pytest.raises(PlantValueError, match=rf"input 'u' is an? {type_name} input"):
                    plant.step(float(bad))
                with pytest.raises(ValueError, match=rf"for the {type_name} input u of FMU 'fake'"):
                    sim.step(float(bad))
