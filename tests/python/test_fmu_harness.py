"""The fmpy harness :class:`lspi.plants.FmuPlant`: life cycle, episodes, parameters and errors."""

from __future__ import annotations

import gc
import math
import os
import pathlib
import re
import time
import zipfile
from typing import Callable

import numpy as np
import pytest


import lspi.plants as plants  # noqa: E402
from lspi.plants.fmu import FmuPlant, PlantError, PlantNotFoundError, PlantValueError  # noqa: E402

PI = math.pi
PENDULUM = "dc_motor_pendulum"
CAR = "car_on_hill"


@pytest.fixture
def pendulum() -> FmuPlant:
    with FmuPlant(plants.path(PENDULUM)) as plant:
        yield plant


def doctored(
    tmp_path: pathlib.Path, name: str, edit: Callable[[str], str], keep_binary: bool = True
) -> pathlib.Path:
    """A copy of FMU ``name`` with its modelDescription.xml passed through ``edit``."""
    out = tmp_path / f"doctored_{name}.fmu"
    with zipfile.ZipFile(plants.path(name)) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            elif not keep_binary:
                continue
            dst.writestr(item, data)
    return out


# --------------------------------------------------------------------------------------------
# lspi.plants.path


def test_path_finds_the_installed_fmus() -> None:
    for name in plants.NAMES:
        p = plants.path(name)
        assert p.name == f"{name}.fmu" and p.parent.name == "fmus" and p.is_file()


def test_path_of_an_unknown_plant_lists_the_known_ones() -> None:
    with pytest.raises(PlantValueError, match="known plants: dc_motor_pendulum, car_on_hill"):
        plants.path("pendulum")
    assert issubclass(PlantValueError, ValueError) and issubclass(PlantValueError, RuntimeError)


def test_path_of_a_missing_fmu(monkeypatch: pytest.MonkeyPatch, tmp_path: pathlib.Path) -> None:
    monkeypatch.setattr(plants, "_FMU_DIR", tmp_path)
    with pytest.raises(PlantNotFoundError, match=r"'car_on_hill' is not installed.*known plants"):
        plants.path(CAR)


# --------------------------------------------------------------------------------------------
# opening


def test_open_resolves_default_inputs_outputs_and_step(pendulum: FmuPlant) -> None:
    assert pendulum.inputs == ("u",)
    assert pendulum.outputs == ("alpha", "alpha_dot")
    assert pendulum.step_size == 0.005
    assert pendulum.time == 0.0
    with FmuPlant(
        str(plants.path(CAR)), inputs=["u"], outputs=["p_dot", "p"], step_size=0.05
    ) as car:
        assert car.outputs == ("p_dot", "p") and car.step_size == 0.05
        np.testing.assert_array_equal(car.reset({"p0": -0.3, "p_dot0": 0.2}), [0.2, -0.3])
        car.step(0.0)
        assert car.time == 0.05
    assert "dc_motor_pendulum" in repr(pendulum)


def test_missing_file(tmp_path: pathlib.Path) -> None:
    missing = tmp_path / "nope.fmu"
    with pytest.raises(PlantNotFoundError, match=re.escape(str(missing))) as info:
        FmuPlant(missing)
    assert isinstance(info.value, FileNotFoundError) and isinstance(info.value, RuntimeError)


def test_not_a_zip(tmp_path: pathlib.Path) -> None:
    bad = tmp_path / "text.fmu"
    bad.write_text("not a zip")
    with pytest.raises(PlantError, match=r"text\.fmu: not an FMU \(not a ZIP archive\)"):
        FmuPlant(bad)


def test_zip_without_model_description(tmp_path: pathlib.Path) -> None:
    bad = tmp_path / "other.fmu"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("readme.txt", "hello")
    with pytest.raises(PlantError, match="not an FMU .the archive has no modelDescription.xml"):
        FmuPlant(bad)


@pytest.mark.parametrize("version", ["1.0", "4.0"])
def test_other_fmi_versions_are_refused(tmp_path: pathlib.Path, version: str) -> None:
    fmu = doctored(
        tmp_path, PENDULUM, lambda xml: xml.replace('fmiVersion="2.0"', f'fmiVersion="{version}"')
    )
    with pytest.raises(PlantError, match=rf"FMI version '{re.escape(version)}' is not supported"):
        FmuPlant(fmu)


def test_model_exchange_only_is_refused(tmp_path: pathlib.Path) -> None:
    def to_model_exchange(xml: str) -> str:
        start = xml.index("<CoSimulation")
        end = xml.index("/>", start) + 2
        return xml[:start] + '<ModelExchange modelIdentifier="dc_motor_pendulum"/>' + xml[end:]

    fmu = doctored(tmp_path, PENDULUM, to_model_exchange)
    with pytest.raises(
        PlantError, match="offers Model Exchange only; FmuPlant needs an FMI 2.0 Co-Simulation FMU"
    ):
        FmuPlant(fmu)


def test_missing_binary_is_refused(tmp_path: pathlib.Path) -> None:
    fmu = doctored(tmp_path, PENDULUM, lambda xml: xml, keep_binary=False)
    with pytest.raises(
        PlantError, match="no binary binaries/.*dc_motor_pendulum.* for this platform"
    ):
        FmuPlant(fmu)


def test_a_guid_mismatch_fails_at_instantiation_with_the_fmu_message(
    tmp_path: pathlib.Path,
) -> None:
    fmu = doctored(tmp_path, PENDULUM, lambda xml: xml.replace("{fed37b9e", "{00000000"))
    with pytest.raises(
        PlantError, match=r"fmi2Instantiate failed.*at t = 0 s.*does not match the binary's GUID"
    ):
        FmuPlant(fmu)


def test_invalid_model_description_is_refused(tmp_path: pathlib.Path) -> None:
    fmu = doctored(
        tmp_path, PENDULUM, lambda xml: xml.replace('causality="input"', 'causality="sideways"')
    )
    with pytest.raises(PlantError, match="invalid modelDescription.xml"):
        FmuPlant(fmu)


def test_unknown_variable_names() -> None:
    with pytest.raises(
        PlantValueError,
        match=r"inputs: the FMU has no variable named 'torque' \(variables: .*alpha",
    ):
        FmuPlant(plants.path(PENDULUM), inputs=["torque"])
    with pytest.raises(PlantValueError, match="outputs: the FMU has no variable named 'theta'"):
        FmuPlant(plants.path(PENDULUM), outputs=["alpha", "theta"])
    with pytest.raises(PlantValueError, match="parameters: the FMU has no variable named 'mass'"):
        FmuPlant(plants.path(CAR), parameters={"mass": 2.0})


def test_variables_with_the_wrong_causality() -> None:
    with pytest.raises(
        PlantValueError, match=r"inputs: variable 'alpha' has causality 'output', expected 'input'"
    ):
        FmuPlant(plants.path(PENDULUM), inputs=["alpha"])
    with pytest.raises(
        PlantValueError, match=r"outputs: variable 'u' has causality 'input', expected 'output'"
    ):
        FmuPlant(plants.path(PENDULUM), outputs=["u"])
    with pytest.raises(PlantValueError, match=r"outputs: variable 'R' has causality 'parameter'"):
        FmuPlant(plants.path(PENDULUM), outputs=["R"])
    with pytest.raises(PlantValueError, match="contain a name twice"):
        FmuPlant(plants.path(PENDULUM), outputs=["alpha", "alpha"])


@pytest.mark.parametrize("step", [0.0, -0.005, math.nan, math.inf])
def test_bad_step_size(step: float) -> None:
    with pytest.raises(PlantValueError, match="step_size"):
        FmuPlant(plants.path(PENDULUM), step_size=step)


# --------------------------------------------------------------------------------------------
# stepping and episodes


def test_step_returns_a_fresh_array_and_advances_time(pendulum: FmuPlant) -> None:
    s0 = pendulum.reset({"alpha0": 0.2, "alpha_dot0": 0.0})
    s1 = pendulum.step(1.0)
    s2 = pendulum.step(np.array([1.0]))
    s3 = pendulum.step([1.0])
    assert s1.shape == (2,) and s1.dtype == np.float64
    assert (
        not np.shares_memory(s1, s2) and not np.array_equal(s1, s2) and not np.array_equal(s2, s3)
    )
    assert pendulum.time == pytest.approx(3 * 0.005, abs=1e-15)
    np.testing.assert_array_equal(s0, [0.2, 0.0])
    assert pendulum.get("alpha") == s3[0]


def test_reset_repeats_an_episode_exactly(pendulum: FmuPlant) -> None:
    initial = {"alpha0": 1.0, "alpha_dot0": -2.0}
    first = [pendulum.reset(initial)] + [pendulum.step(math.sin(k / 10)) for k in range(300)]
    pendulum.reset({"alpha0": -2.0})  # another episode in between
    [pendulum.step(3.0) for _ in range(50)]
    second = [pendulum.reset(initial)] + [pendulum.step(math.sin(k / 10)) for k in range(300)]
    np.testing.assert_array_equal(np.array(first), np.array(second))
    assert pendulum.time == pytest.approx(300 * 0.005, rel=1e-12)


def test_reset_without_initial_uses_the_start_values(pendulum: FmuPlant) -> None:
    pendulum.reset({"alpha0": 1.0, "alpha_dot0": 1.0})
    pendulum.step(0.0)
    np.testing.assert_array_equal(pendulum.reset(), [-PI, 0.0])  # modelDescription start values
    assert pendulum.time == 0.0


def test_reset_does_not_extract_again(pendulum: FmuPlant) -> None:
    tmpdir = pendulum._res.tmpdir
    assert tmpdir is not None and os.path.isdir(tmpdir)
    before = sorted(str(p) for p in pathlib.Path(tmpdir).rglob("*"))
    slave = pendulum._res.slave
    for _ in range(20):
        pendulum.reset({"alpha0": 0.1})
    assert pendulum._res.tmpdir == tmpdir and pendulum._res.slave is slave
    assert sorted(str(p) for p in pathlib.Path(tmpdir).rglob("*")) == before


def test_close_releases_everything() -> None:
    plant = FmuPlant(plants.path(PENDULUM))
    tmpdir = plant._res.tmpdir
    assert tmpdir is not None and os.path.isdir(tmpdir)
    plant.close()
    plant.close()  # idempotent
    assert plant.closed and not os.path.exists(tmpdir)
    with pytest.raises(PlantError, match="closed"):
        plant.step(0.0)
    with pytest.raises(PlantError, match="closed"):
        plant.reset()
    with FmuPlant(plants.path(CAR)) as car:
        tmpdir = car._res.tmpdir
    assert car.closed and not os.path.exists(tmpdir)


def test_a_forgotten_plant_is_cleaned_up_by_the_finalizer() -> None:
    plant = FmuPlant(plants.path(PENDULUM))
    tmpdir = plant._res.tmpdir
    plant.step(0.0)
    del plant
    gc.collect()
    assert tmpdir is not None and not os.path.exists(tmpdir)


def test_failed_open_leaves_no_temporary_folder(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    fmu = doctored(tmp_path, PENDULUM, lambda xml: xml.replace("{fed37b9e", "{00000000"))
    with pytest.raises(PlantError):
        FmuPlant(fmu)
    with pytest.raises(PlantError):
        FmuPlant(plants.path(PENDULUM), parameters={"J": 0.0})  # FMU rejects it at initialization
    assert [p.name for p in tmp_path.iterdir()] == [fmu.name]


def test_two_plants_of_one_fmu_are_independent() -> None:
    with FmuPlant(plants.path(PENDULUM)) as a, FmuPlant(plants.path(PENDULUM)) as b:
        a.reset({"alpha0": 0.5})
        b.reset({"alpha0": -0.5})
        for _ in range(100):
            ya, yb = a.step(1.0), b.step(-1.0)
        np.testing.assert_allclose(ya, -yb, rtol=0, atol=1e-12)  # mirror images
        assert a._res.tmpdir != b._res.tmpdir


# --------------------------------------------------------------------------------------------
# parameters


def test_set_parameters_persist_across_resets(pendulum: FmuPlant) -> None:
    pendulum.set_parameters({"R": 5.0, "K": 0.06})
    assert pendulum.get("R") == 5.0  # tunable: at once
    pendulum.reset({"alpha0": 0.3})
    assert (pendulum.get("R"), pendulum.get("K")) == (5.0, 0.06)
    pendulum.reset()
    assert pendulum.get("R") == 5.0


def test_fixed_parameters_take_effect_at_the_next_reset(pendulum: FmuPlant) -> None:
    pendulum.set_parameters({"n_substeps": 3, "alpha0": 0.7})
    assert pendulum.get("n_substeps") == 1.0 and pendulum.get("alpha0") == -PI
    np.testing.assert_array_equal(pendulum.reset(), [0.7, 0.0])
    assert pendulum.get("n_substeps") == 3.0
    np.testing.assert_array_equal(
        pendulum.reset({"alpha0": 0.1}), [0.1, 0.0]
    )  # initial: this episode only
    np.testing.assert_array_equal(pendulum.reset(), [0.7, 0.0])


def test_parameters_given_to_the_constructor() -> None:
    with FmuPlant(plants.path(CAR), parameters={"m": 2.0, "p0": 0.25, "n_substeps": 20}) as car:
        assert (car.get("m"), car.get("n_substeps")) == (2.0, 20.0)
        np.testing.assert_array_equal(car.reset(), [0.25, 0.0])


def test_bad_parameter_names_and_values(pendulum: FmuPlant) -> None:
    with pytest.raises(PlantValueError, match="set_parameters: the FMU has no variable named 'Rr'"):
        pendulum.set_parameters({"Rr": 1.0})
    with pytest.raises(
        PlantValueError, match=r"variable 'u' has causality 'input'; only parameter"
    ):
        pendulum.set_parameters({"u": 1.0})
    with pytest.raises(
        PlantValueError, match=r"set_parameters\['R'\]: expected a finite number, got nan"
    ):
        pendulum.set_parameters({"R": math.nan})
    with pytest.raises(PlantValueError, match=r"'n_substeps' is an Integer parameter: expected an integral value, "
                                              r"got 2.5"):
        pendulum.set_parameters({"n_substeps": 2.5})
    with pytest.raises(  # the rules of the Integer inputs (integer_inputs.py): the declared range
        PlantValueError,
        match=r"set_parameters\['n_substeps'\]: parameter 'n_substeps' is an Integer parameter with values in "
              r"\[1, 1000000\]: got 0.0",
    ):
        pendulum.set_parameters({"n_substeps": 0})
    with pytest.raises(
        PlantValueError, match=r"set_parameters\['b'\]: -1 is outside the range \[0, inf\]"
    ):
        pendulum.set_parameters({"b": -1.0})
    with pytest.raises(PlantValueError, match="expected a mapping"):
        pendulum.set_parameters([("R", 1.0)])  # type: ignore[arg-type]
    assert pendulum.get("R") == 9.5  # nothing was set
    pendulum.step(0.0)  # and the plant still runs


def test_bad_reset_values(pendulum: FmuPlant) -> None:
    with pytest.raises(
        PlantValueError, match="reset.initial.: the FMU has no variable named 'alpha_0'"
    ):
        pendulum.reset({"alpha_0": 0.0})
    with pytest.raises(PlantValueError, match=r"variable 'alpha' has causality 'output'"):
        pendulum.reset({"alpha": 0.0})
    with pytest.raises(
        PlantValueError,
        match=r"reset\(initial\)\['alpha_dot0'\]: expected a finite number, got inf",
    ):
        pendulum.reset({"alpha0": 0.0, "alpha_dot0": math.inf})
    pendulum.step(0.0)  # the plant was left as it was


# --------------------------------------------------------------------------------------------
# inputs and FMU errors


@pytest.mark.parametrize(
    "bad", [math.nan, math.inf, -math.inf, np.float64("nan"), [math.nan], np.array([np.inf])]
)
def test_non_finite_inputs_are_refused(pendulum: FmuPlant, bad: object) -> None:
    with pytest.raises(
        PlantValueError,
        match=r"dc_motor_pendulum.fmu: step\(u\): input 'u' is .* at t = 0 s; inputs must be finite",
    ):
        pendulum.step(bad)  # type: ignore[arg-type]
    assert pendulum.time == 0.0
    pendulum.step(0.0)


def test_wrong_number_of_inputs(pendulum: FmuPlant) -> None:
    with pytest.raises(
        PlantValueError, match=r"expected 1 value\(s\) for the inputs \['u'\], got 2"
    ):
        pendulum.step([1.0, 2.0])
    with pytest.raises(PlantValueError, match="got 0"):
        pendulum.step()


def test_an_fmu_error_names_the_file_the_call_and_the_time() -> None:
    # a velocity so large that p_dot^2 overflows: the FMU's fmi2DoStep returns fmi2Error
    with FmuPlant(plants.path(CAR)) as car:
        car.reset({"p0": 0.5, "p_dot0": 1e200})
        with pytest.raises(
            PlantError,
            match=r"car_on_hill\.fmu: fmi2DoStep returned error at t = 0 s "
            r"\(step size 0\.1 s\)\. The FMU logged: fmi2DoStep: state '.*' is not finite",
        ) as info:
            car.step(0.0)
        assert not isinstance(info.value, ValueError)
        with pytest.raises(
            PlantError, match=r"not possible after a failed FMU call; call reset\(\) first"
        ):
            car.step(0.0)
        np.testing.assert_array_equal(car.reset({"p0": -0.5}), [-0.5, 0.0])  # reset recovers
        car.step(4.0)
        car.step(4.0)
        assert car.time == pytest.approx(0.2)


def test_a_value_the_fmu_rejects(pendulum: FmuPlant) -> None:
    # J >= 0 passes the model description's min, but the FMU wants J > 0
    pendulum.step(0.0)
    with pytest.raises(
        PlantError,
        match=r"fmi2SetReal returned error at t = 0.005 s \(setting J\)\. "
        r"The FMU logged: fmi2SetReal: value 0 for 'J' is outside its range \(0, inf\]",
    ):
        pendulum.set_parameters({"J": 0.0})
    assert pendulum.get("J") == 1.91e-4  # not kept
    with pytest.raises(PlantError, match="call reset"):
        pendulum.step(0.0)
    pendulum.reset()
    pendulum.step(0.0)


def test_an_fmu_call_error_through_fmpy_high_level_calls(pendulum: FmuPlant) -> None:
    # fmpy raises FMICallException; the harness turns it into PlantError with the FMU's message
    with pytest.raises(
        PlantError,
        match=r"fmi2SetupExperiment returned error at t = 0 s.*not allowed in state .step complete.",
    ):
        pendulum._call("fmi2SetupExperiment", pendulum._res.slave.setupExperiment, None, 0.0, None)
    pendulum.reset()


def test_a_step_the_fmu_rejects(pendulum: FmuPlant) -> None:
    # a communication point that is not the FMU's time: fmi2DoStep returns fmi2Error
    pendulum.step(0.0)
    pendulum._time = 1.0  # simulate a host that lost track of time
    with pytest.raises(
        PlantError, match=r"fmi2DoStep returned error at t = 1 s.*differs from the FMU's time"
    ):
        pendulum.step(0.0)
    pendulum.reset()
    assert pendulum.time == 0.0


def test_negative_step_size_rejected_by_the_fmu(pendulum: FmuPlant) -> None:
    pendulum._h_c.value = -0.005  # bypass the harness's own check to reach the FMU
    with pytest.raises(
        PlantError,
        match=r"fmi2DoStep returned error at t = 0 s.*communicationStepSize must be finite and > 0, got -0.005",
    ):
        pendulum.step(0.0)


# --------------------------------------------------------------------------------------------
# timing (printed, not asserted; what the timed loops compute is)


def test_report_cost_per_step(capsys: pytest.CaptureFixture[str]) -> None:
    # Each of the two timed loops holds u = 0.5 V from alpha = 0.1 for 3 x 100 s of simulated time.
    # The damped pendulum settles long before (deviations decay as exp(-(b + K^2/R) t / 2J), rate
    # 0.8 / s) where gravity balances the motor, m g l sin(alpha) + K u / R = 0, hanging down:
    # alpha = -pi + asin(K u / (R m g l)), alpha' = 0. GUIDE section 3's constants, independent of
    # the FMU; an RK4 step keeps an equilibrium exactly.
    n = 20000
    m, g, length, K, R = 0.055, 9.81, 0.042, 0.0536, 9.5
    settled = [-PI + math.asin(K * 0.5 / (R * m * g * length)), 0.0]
    with FmuPlant(plants.path(PENDULUM)) as plant:
        plant.reset({"alpha0": 0.1})
        slave = plant._res.slave
        vr_u = [v.valueReference for v in plant.model_description.modelVariables if v.name == "u"]
        vr_y = [
            v.valueReference
            for v in plant.model_description.modelVariables
            if v.causality == "output"
        ]
        h, t = plant.step_size, plant.time

        best_fmpy = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(n):
                slave.setReal(vr_u, [0.5])
                slave.doStep(t, h)
                t += h
                y = np.array(slave.getReal(vr_y))
            best_fmpy = min(best_fmpy, (time.perf_counter() - t0) / n)
        np.testing.assert_allclose(y, settled, rtol=0, atol=1e-9)
        plant.reset({"alpha0": 0.1})  # the same episode again, now through FmuPlant.step

        best_plant = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(n):
                y = plant.step(0.5)
            best_plant = min(best_plant, (time.perf_counter() - t0) / n)
        assert y.shape == (2,)
        np.testing.assert_allclose(y, settled, rtol=0, atol=1e-9)
        assert plant.time == pytest.approx(3 * n * h, rel=1e-12)
    with capsys.disabled():
        print(
            f"\n[timing] pendulum step: fmpy high-level setReal/doStep/getReal {best_fmpy * 1e6:.2f} us, "
            f"FmuPlant.step {best_plant * 1e6:.2f} us (best of 3 x {n} steps)"
        )
