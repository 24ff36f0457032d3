"""Issue 12, CVODE for Model Exchange FMUs: ``solver="cvode"`` on the native host
(lspi._core.FmuModelExchangeSimulator, Debian's SUNDIALS) and through fmpy (its own SUNDIALS
binding, fmpy.sundials), against RK4 with many sub-steps as a converged reference, on the non-stiff
tests/fmus/pendulum_me and on the stiff tests/fmus/pendulum_stiff_me (the motor's inductance kept:
L/R = 1.05e-4 s), where RK4 at the 5 ms sampling period diverges; state events on car_me."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lspi import _core
from lspi.plants import PlantError, PlantValueError
from lspi.plants.fmi2_me_session import FmuModelExchangePlant
from lspi.tasks import PlantSpec, fmu_simulator, make_environment

from fmu_builder import build_fmu

# The native host's CVODE is a build option (LSPI_WITH_CVODE); fmpy brings its own SUNDIALS, so the
# fmpy halves run either way.
needs_native_cvode = pytest.mark.skipif(not _core.cvode_available(),
                                        reason="lspi built without CVODE (LSPI_WITH_CVODE)")
BACKENDS = [pytest.param("native", marks=needs_native_cvode), "fmpy"]

PENDULUM = PlantSpec("", "u", ("alpha", "alpha_dot"))
STIFF = PlantSpec("", "u", ("alpha", "alpha_dot", "i"))
START = [-math.pi + 0.2, 1.0]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmus")
    return {name: build_fmu(name, folder, wrapper="me") for name in ("pendulum_me", "pendulum_stiff_me", "car_me")}


def test_the_stiff_fmu_passes_fmpy_validate(fmus):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmus["pendulum_stiff_me"])) == []


def voltage(i: int) -> float:
    return 3.0 if (i // 40) % 2 else -3.0


def run(sim, start, steps):
    sim.set_state(np.asarray(start, dtype=float))
    out = np.empty((steps, len(start)))
    for i in range(steps):
        out[i] = sim.step(voltage(i))
    return out


def angle_error(a, b):
    """The largest difference, the angle compared modulo 2 pi (a wrap at +-pi is no error)."""
    d = np.abs(a - b)
    d[:, 0] = np.minimum(d[:, 0], 2 * math.pi - d[:, 0])
    return float(d.max())


@pytest.mark.parametrize("backend", BACKENDS)
def test_cvode_matches_converged_rk4_on_the_pendulum(fmus, backend):
    # RK4 with 64 sub-steps per 5 ms is converged far below the tolerance; 100 steps of swing-up
    reference = run(fmu_simulator(fmus["pendulum_me"], PENDULUM, "native", interface="me", substeps=64), START, 100)
    errors = {}
    for rtol in (1e-5, 1e-9):
        sim = fmu_simulator(fmus["pendulum_me"], PENDULUM, backend, interface="me", solver="cvode", rtol=rtol,
                            atol=rtol / 100)
        errors[rtol] = angle_error(run(sim, START, 100), reference)
    # the global error falls with rtol (about 10^3 rtol after 0.5 s of swing-up, measured)
    assert errors[1e-9] < 1e4 * 1e-9
    assert errors[1e-9] < errors[1e-5] / 100


@pytest.mark.parametrize("backend", BACKENDS)
def test_cvode_is_stable_on_the_stiff_pendulum_where_rk4_diverges(fmus, backend):
    start = START + [0.0]
    with pytest.raises((_core.FmuError, PlantError)):  # RK4, h R / L = 47.5: the states overflow
        x = run(fmu_simulator(fmus["pendulum_stiff_me"], STIFF, backend, interface="me"), start, 40)
        assert not np.all(np.abs(x) < 1e6)  # (or they are merely huge)
        raise PlantError("diverged")
    reference = run(fmu_simulator(fmus["pendulum_stiff_me"], STIFF, "native", interface="me", substeps=100),
                    start, 60)
    got = run(fmu_simulator(fmus["pendulum_stiff_me"], STIFF, backend, interface="me", solver="cvode", rtol=1e-8,
                            atol=1e-10), start, 60)
    assert angle_error(got, reference) < 1e-4


@needs_native_cvode
def test_native_cvode_locates_car_me_state_events_as_bisection_does(fmus):
    spec = PlantSpec("", "u", ("p", "p_dot"))
    ref = fmu_simulator(fmus["car_me"], spec, "native", interface="me", substeps=100)
    sim = fmu_simulator(fmus["car_me"], spec, "native", interface="me", solver="cvode", rtol=1e-10, atol=1e-12)
    for s in (ref, sim):
        s.set_state(np.array([-0.1, 1.5]))
        s.step(-4.0)
    assert sim.events == ref.events == 1
    assert abs(sim.last_event_time - ref.last_event_time) < 1e-8


@needs_native_cvode
def test_the_solver_reaches_make_environment_and_its_repr(fmus):
    env = make_environment("pendulum_swingup", fmu=fmus["pendulum_me"], spec=PENDULUM, interface="me",
                           solver="cvode", rtol=1e-7)
    assert env.simulator.solver == "cvode" and env.simulator.rtol == 1e-7 and env.simulator.atol == 1e-8
    assert "solver=cvode" in repr(env.simulator)
    default = make_environment("pendulum_swingup", fmu=fmus["pendulum_me"], spec=PENDULUM, interface="me")
    assert default.simulator.solver == "rk4"  # the default is unchanged


@needs_native_cvode
def test_bad_solver_arguments_are_value_errors_naming_them(fmus):
    me = fmus["pendulum_me"]
    with pytest.raises(ValueError, match="solver: expected 'rk4'"):
        fmu_simulator(me, PENDULUM, "native", interface="me", solver="euler")
    with pytest.raises(ValueError, match="substeps: only for solver='rk4'"):
        fmu_simulator(me, PENDULUM, "native", interface="me", solver="cvode", substeps=4)
    with pytest.raises(ValueError, match="rtol: only for solver='cvode'"):
        fmu_simulator(me, PENDULUM, "fmpy", interface="me", rtol=1e-6)
    with pytest.raises(ValueError, match="solver: only for a Model Exchange FMU"):
        fmu_simulator(me, PENDULUM, "native", interface="cs", solver="cvode")
    with pytest.raises(ValueError, match="rtol"):
        fmu_simulator(me, PENDULUM, "native", interface="me", solver="cvode", rtol=0.0)
    with pytest.raises(ValueError, match="atol"):
        fmu_simulator(me, PENDULUM, "native", interface="me", solver="cvode", atol=float("nan"))
    with pytest.raises(PlantValueError, match="atol"):
        FmuModelExchangePlant(me, inputs=["u"], outputs=["alpha"], solver="cvode", atol=-1.0)
    with pytest.raises(PlantValueError, match="solver"):
        FmuModelExchangePlant(me, inputs=["u"], outputs=["alpha"], solver="CVode")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name, value", [
    ("rtol", 1.0), ("rtol", 10.0), ("rtol", 10**400), ("rtol", True), ("rtol", "1e-6"), ("rtol", float("inf")),
    ("atol", float("inf")), ("atol", True), ("atol", 10**400), ("max_steps", 0), ("max_steps", True),
    ("max_steps", 1.5), ("max_steps", 2**31),
])
def test_cvode_options_out_of_the_rule_are_value_errors_on_both_hosts(fmus, backend, name, value):
    # the rule (lspi.plants.native.cvode_tolerance_rule, me_solver.cpp): rtol in [1e-15, 1), atol
    # finite > 0, max_steps in [1, 2**31 - 1], no bools; a ValueError naming the argument before
    # any FMI call, not pybind11's TypeError or an OverflowError
    with pytest.raises(ValueError, match=f"^{name}: expected"):
        fmu_simulator(fmus["pendulum_me"], PENDULUM, backend, interface="me", solver="cvode", **{name: value})


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_rules_edges_are_accepted_and_max_steps_reaches_the_solver(fmus, backend):
    sim = fmu_simulator(fmus["pendulum_me"], PENDULUM, backend, interface="me", solver="cvode", rtol=0.5,
                        atol=1e300)
    sim.set_state(np.asarray(START))
    assert np.isfinite(sim.step(1.0)).all()
    # one CVODE step cannot cover a 5 ms period at rtol 1e-10 (its first step is far shorter)
    env = make_environment("pendulum_swingup", backend, fmu=fmus["pendulum_me"], spec=PENDULUM, interface="me",
                           solver="cvode", rtol=1e-10, atol=1e-12, max_steps=1)
    env.simulator.set_state(np.asarray(START))
    with pytest.raises(Exception, match="(?i)mxstep|max|steps"):
        env.simulator.step(1.0)
    roomy = make_environment("pendulum_swingup", backend, fmu=fmus["pendulum_me"], spec=PENDULUM, interface="me",
                             solver="cvode", rtol=1e-10, atol=1e-12, max_steps=100000)
    roomy.simulator.set_state(np.asarray(START))
    assert np.isfinite(roomy.simulator.step(1.0)).all()


@needs_native_cvode
def test_the_direct_constructors_refuse_the_other_solvers_options(fmus):
    from lspi.plants.native import NativeFmuModelExchangePlant

    me = fmus["pendulum_me"]
    outputs = ["alpha", "alpha_dot"]
    for make in (lambda **kw: NativeFmuModelExchangePlant(me, "u", outputs, outputs, **kw),
                 lambda **kw: FmuModelExchangePlant(me, inputs=["u"], outputs=outputs, **kw)):
        with pytest.raises(ValueError, match="rtol: only for solver='cvode'"):
            make(solver="rk4", rtol=1e-3)
        with pytest.raises(ValueError, match="max_steps: only for solver='cvode'"):
            make(max_steps=10)
        with pytest.raises(ValueError, match="substeps: only for solver='rk4'"):
            make(solver="cvode", substeps=0)
        with pytest.raises(ValueError, match="substeps: only for solver='rk4'"):
            make(solver="cvode", substeps=1)
        with pytest.raises(ValueError, match="substeps: expected"):
            make(substeps=0)
        assert make(substeps=2).substeps == 2
