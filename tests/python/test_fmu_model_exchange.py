"""Issue 12, FMI 2.0 Model Exchange: tests/fmus/pendulum_me (the DC-motor pendulum as an ME FMU,
plants/common/fmi2_me.c) stepped by fixed-step RK4, through the native host
(lspi._core.FmuModelExchangeSimulator) and through fmpy (lspi.plants.fmi2_me_session), gives the
shipped co-simulation pendulum's trajectories bit for bit: the same equations, the same RK4
expressions evaluated in the same order without fused multiply-adds, and the co-simulation
wrapper's wrap-and-clip after each step happening at the ME FMU's time event at the step's end."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.plants import FmuPlant, PlantError, PlantValueError, path
from lspi.plants.fmi2_me_session import FmuModelExchangePlant
from lspi.plants.native import NativeFmuModelExchangePlant, NativeFmuPlant, choose_interface, native_simulator
from lspi.tasks import PlantSpec, fmu_simulator, make_environment

from fmu_builder import build_fmu

ME_SPEC = PlantSpec("", "u", ("alpha", "alpha_dot"))  # the states' own start values set the initial state
STARTS = ([-math.pi + 0.2, 1.0], [0.3, -20.0], [-math.pi, 0.0], [3.1, 40.0])


@pytest.fixture(scope="module")
def me_fmu(tmp_path_factory):
    return build_fmu("pendulum_me", tmp_path_factory.mktemp("fmus"), wrapper="me")


def voltage(i: int) -> float:
    return 3.0 if (i // 40) % 2 else -3.0  # swings the pendulum over the top, where the angle is wrapped


def trajectory(env, start, steps=300):
    state = env.reset_to(np.asarray(start, dtype=float))
    states = [np.asarray(state)]
    for i in range(steps):
        state, *_ = env.step(voltage(i))
        states.append(np.asarray(state))
    return np.array(states)


def plant_trajectory(plant, initial, steps=300):
    states = [plant.reset(initial)]
    for i in range(steps):
        states.append(plant.step(voltage(i)))
    return np.array(states)


def test_the_me_fmu_passes_fmpy_validate(me_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(me_fmu)) == []


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_the_me_pendulum_gives_the_shipped_cs_pendulums_trajectories_bit_for_bit(me_fmu, backend):
    shipped = make_environment("pendulum_swingup", backend=backend)
    me = make_environment("pendulum_swingup", backend=backend, fmu=me_fmu, spec=ME_SPEC)  # ME: the only interface
    assert isinstance(me.simulator, NativeFmuModelExchangePlant if backend == "native" else lspi.tasks.FmuPlantSimulator)
    for start in STARTS:
        expected = trajectory(shipped, start)
        got = trajectory(me, start)
        assert np.abs(expected[:, 0]).max() > 3.0  # the angle passed the top and was wrapped
        assert np.array_equal(got, expected)


def test_sub_steps_agree_with_the_cs_fmus_n_substeps_on_both_backends(me_fmu):
    # The shipped CS FMU with its Integer parameter n_substeps = 4, against RK4 in 4 sub-steps here.
    with FmuPlant(path("dc_motor_pendulum"), inputs=["u"], outputs=["alpha", "alpha_dot"],
                  parameters={"n_substeps": 4}) as cs, \
            FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"], substeps=4) as me, \
            NativeFmuModelExchangePlant(me_fmu, "u", ("alpha", "alpha_dot"), (), substeps=4) as native:
        assert me.substeps == 4 and native.substeps == 4
        for a0, w0 in STARTS:
            expected = plant_trajectory(cs, {"alpha0": a0, "alpha_dot0": w0})
            assert np.array_equal(plant_trajectory(me, {"alpha": a0, "alpha_dot": w0}), expected)
            native.set_state([a0, w0])
            got = [np.array([a0, w0])] + [native.step(voltage(i)) for i in range(300)]
            assert np.array_equal(np.array(got), expected)
        assert native.events == 300  # one time event per sampling period
        assert me.events == 300


def test_one_sub_step_differs_from_four(me_fmu):
    with FmuModelExchangePlant(me_fmu, substeps=1) as one, FmuModelExchangePlant(me_fmu, substeps=4) as four:
        a = plant_trajectory(one, {"alpha": 0.5, "alpha_dot": 0.0}, 100)
        b = plant_trajectory(four, {"alpha": 0.5, "alpha_dot": 0.0}, 100)
    assert not np.array_equal(a, b)
    assert np.allclose(a, b, rtol=0, atol=1e-5)  # both RK4, of the same ODE


def test_a_tunable_parameter_changed_mid_episode_goes_through_event_mode(me_fmu):
    with FmuPlant(path("dc_motor_pendulum"), inputs=["u"], outputs=["alpha", "alpha_dot"]) as cs, \
            FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"]) as me:
        cs.reset({"alpha0": 0.4, "alpha_dot0": 0.0})
        me.reset({"alpha": 0.4, "alpha_dot": 0.0})
        for i in range(200):
            if i == 80:
                cs.set_parameters({"R": 12.0})
                me.set_parameters({"R": 12.0})
            assert np.array_equal(me.step(voltage(i)), cs.step(voltage(i)))
        assert me.get("R") == 12.0


def test_the_interface_is_co_simulation_when_the_fmu_has_it_else_model_exchange(me_fmu):
    shipped = path("dc_motor_pendulum")
    assert choose_interface(shipped, None) == "cs"
    assert choose_interface(me_fmu, None) == "me"
    assert choose_interface(shipped, "me") == "me"  # asked for: the host then says it has none
    assert isinstance(native_simulator(shipped, "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0")),
                      NativeFmuPlant)
    sim = native_simulator(me_fmu, "u", ("alpha", "alpha_dot"), (), substeps=3)
    assert isinstance(sim, _core.FmuModelExchangeSimulator) and sim.substeps == 3
    assert "substeps=3" in repr(sim)


def test_the_wrong_interface_is_a_clear_error(me_fmu):
    shipped = path("dc_motor_pendulum")
    with pytest.raises(_core.FmuError, match=r"no ModelExchange element \(the FMU is Co-Simulation only"):
        fmu_simulator(shipped, PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0")),
                      interface="me")
    with pytest.raises(PlantError, match="Co-Simulation only"):
        fmu_simulator(shipped, PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0")), "fmpy",
                      interface="me")
    with pytest.raises(_core.FmuError, match=r"no CoSimulation element \(the FMU is Model Exchange only\)"):
        fmu_simulator(me_fmu, ME_SPEC, interface="cs")
    with pytest.raises(PlantError, match="Model Exchange only"):
        fmu_simulator(me_fmu, ME_SPEC, "fmpy", interface="cs")
    with pytest.raises(ValueError, match="interface: expected 'cs'"):
        fmu_simulator(me_fmu, ME_SPEC, interface="model exchange")


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_bad_arguments_name_the_argument(me_fmu, backend):
    for substeps in (-1, 0):
        with pytest.raises(ValueError, match="substeps"):
            fmu_simulator(me_fmu, ME_SPEC, backend, substeps=substeps)
    with pytest.raises(ValueError, match="substeps: only for a Model Exchange FMU"):
        fmu_simulator(path("dc_motor_pendulum"), PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0")),
                      backend, substeps=2)
    with pytest.raises(ValueError, match="'theta'"):
        fmu_simulator(me_fmu, PlantSpec("", "u", ("theta", "alpha_dot")), backend)
    with pytest.raises(ValueError, match="'v'"):
        fmu_simulator(me_fmu, PlantSpec("", "v", ("alpha", "alpha_dot")), backend)
    with pytest.raises(ValueError, match="der\\(alpha\\)"):  # a derivative cannot set the initial state
        fmu_simulator(me_fmu, PlantSpec("", "u", ("alpha", "alpha_dot"), ("alpha", "der(alpha)")), backend)


def test_fmpy_plant_rejects_bad_substeps_with_a_plant_value_error(me_fmu):
    for bad in (0, -3, 1.5, True):
        with pytest.raises(PlantValueError, match="substeps"):
            FmuModelExchangePlant(me_fmu, substeps=bad)


def test_a_failed_call_names_the_call_and_time_and_reset_recovers(me_fmu):
    with FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"]) as me:
        me.set_parameters({"J": 1e-320})  # the state overflows in the first RK4 stage
        me.reset({"alpha": 0.5, "alpha_dot": 0.0})
        with pytest.raises(PlantError, match=r"fmi2SetContinuousStates returned error at t = 0 s.*not finite"):
            me.step(3.0)
        with pytest.raises(PlantError, match="failed FMU call"):
            me.step(0.0)
        me.set_parameters({"J": 1.91e-4})
        me.reset({"alpha": 0.5, "alpha_dot": 0.0})
        assert np.all(np.isfinite(me.step(0.0)))
    sim = NativeFmuModelExchangePlant(me_fmu, "u", ("alpha", "alpha_dot"), (), parameters={"J": 1e-320})
    sim.set_state([0.5, 0.0])
    with pytest.raises(_core.FmuError, match=r"FMU 'pendulum_me': fmi2SetContinuousStates returned fmi2Error at t = 0"):
        sim.step(3.0)


def test_an_agent_learns_the_same_on_the_me_pendulum_natively(me_fmu):
    results = []
    for env in (make_environment("pendulum_swingup"),
                make_environment("pendulum_swingup", fmu=me_fmu, spec=ME_SPEC, interface="me", substeps=1)):
        agent = lspi.Aolspi([0.2, 50.0], action_range=(-3.0, 3.0), seed=4, solver="sherman-morrison")
        agent.learn(env, 10, 150)
        results.append((np.asarray(agent.dictionary), agent.theta))
    assert np.array_equal(results[0][0], results[1][0]) and np.array_equal(results[0][1], results[1][1])


@pytest.fixture(scope="module")
def car_me_fmu(tmp_path_factory):
    return build_fmu("car_me", tmp_path_factory.mktemp("fmus"), wrapper="me")


@pytest.mark.parametrize("backend", ["native", "fmpy"])
def test_state_events_reproduce_the_cs_cars_located_switches(car_me_fmu, backend):
    # H'' of the car's hill jumps at p = 0: the ME car's event indicator changes sign there, and both
    # hosts locate it by the CS wrapper's bisection, so the ME car (10 sub-steps) is the CS car.
    shipped = make_environment("car_on_hill", backend=backend)
    me = make_environment("car_on_hill", backend=backend, fmu=car_me_fmu, spec=PlantSpec("", "u", ("p", "p_dot")),
                          substeps=10)
    crossed = 0
    for start in ([-0.1, 1.5], [0.2, -1.0], [-0.5, 0.0], [0.05, 0.3]):
        for env in (shipped, me):
            env.reset_to(np.asarray(start))
        a_states, b_states = [], []
        for i in range(40):
            u = 4.0 if (i // 5) % 2 else -4.0
            a, _, a_done, *_ = shipped.step(u)
            b, _, b_done, *_ = me.step(u)
            a_states.append(np.asarray(a))
            b_states.append(np.asarray(b))
            assert a_done == b_done
            if a_done:
                break
        a_arr, b_arr = np.array(a_states), np.array(b_states)
        assert np.array_equal(b_arr, a_arr)
        crossed += int(np.any(np.diff(np.sign(a_arr[:, 0])) != 0) or np.sign(a_arr[0, 0]) != np.sign(start[0]))
    assert crossed >= 2  # some trajectories cross p = 0, where the event is located


def test_time_events_inside_a_step_shorten_it_alike_on_both_backends(me_fmu):
    # sample_period = half the step: a time event in the middle of every step, where both hosts
    # shorten the sub-step (the same arithmetic, so the same numbers), and one at its end.
    parameters = {"sample_period": 0.0025}
    with FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"], parameters=parameters) as me, \
            NativeFmuModelExchangePlant(me_fmu, "u", ("alpha", "alpha_dot"), (), parameters=parameters) as native:
        expected = plant_trajectory(me, {"alpha": 2.9, "alpha_dot": 30.0}, 200)
        native.set_state([2.9, 30.0])
        got = [np.array([2.9, 30.0])] + [native.step(voltage(i)) for i in range(200)]
        assert np.array_equal(np.array(got), expected)
        assert me.events == native.events == 400
    with FmuModelExchangePlant(me_fmu, substeps=2, parameters=parameters) as halves:
        # two sub-steps of h / 2 meet the same events at their ends: the same up to the rounding of
        # the shortened steps' lengths
        assert np.allclose(plant_trajectory(halves, {"alpha": 2.9, "alpha_dot": 30.0}, 200), expected,
                           rtol=1e-12, atol=1e-12)


def test_an_fmu_that_asks_to_terminate_is_a_plant_error_until_reset(me_fmu):
    with FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"]) as me:
        me.reset({"alpha": 0.5, "alpha_dot": 0.0})
        me.step(0.0)
        real = me._new_discrete_states

        def asks_to_terminate(c, info_ref):  # the FMU's answer, with terminateSimulation set
            status = real(c, info_ref)
            me._event_info.terminateSimulation = 1
            return status

        me._new_discrete_states = asks_to_terminate
        with pytest.raises(PlantError, match=r"fmi2NewDiscreteStates succeeded but the FMU asks to terminate the "
                                             r"simulation at t = 0.01 s"):
            me.step(0.0)  # its time event at the end of the step
        with pytest.raises(PlantError, match="failed FMU call"):
            me.step(0.0)
        me._new_discrete_states = real
        assert np.all(np.isfinite(me.reset({"alpha": 0.5, "alpha_dot": 0.0})))
        assert np.all(np.isfinite(me.step(0.0)))


def test_non_finite_outputs_of_the_fmpy_me_plant_end_the_episode_with_a_named_error(me_fmu):
    # The refusal of tests/python/test_plant_faults.py (NaN or inf outputs given with fmi2OK) on the
    # Model Exchange path: the outputs are made non-finite after they were read.
    with FmuModelExchangePlant(me_fmu, inputs=["u"], outputs=["alpha", "alpha_dot"]) as plant:
        plant.reset({"alpha": 0.3, "alpha_dot": 0.0})
        read = plant._get_outputs

        def broken() -> int:
            status = read()
            plant._out_buf[1] = math.inf
            return status

        plant._get_outputs = broken
        with pytest.raises(PlantError, match=r"fmi2GetReal gave alpha_dot = inf.*outputs must be finite"):
            plant.step(1.0)
        with pytest.raises(PlantError, match="call reset"):
            plant.step(1.0)
        plant._get_outputs = read
        plant.reset({"alpha": 0.3, "alpha_dot": 0.0})  # a new episode on the same instance
        assert np.isfinite(plant.step(1.0)).all()


def test_a_step_far_longer_than_the_event_period_is_refused_not_endless(me_fmu):
    """The second review: with step_size 1e300 one native ME step worked through ~1e302 time events
    (the FMU's after-step event every sample_period) and never returned. Past 10^6 events in one
    step it is refused, naming why; the simulator takes a normal step size afterwards."""
    from lspi import _core
    from lspi.plants.native import native_simulator

    sim = native_simulator(me_fmu, "u", ("alpha", "alpha_dot"), (), step_size=1e300)
    sim.set_state(np.array([0.3, 0.0]))
    with pytest.raises(_core.FmuError, match="more than 1000000 time or state events in one step"):
        sim.step(1.0)


# --- a state event exactly on a communication point (tests/fmus/ramp_me) ---------------------
#
# x' = u below x_switch = 1 and 2u at or above it: x(t) is piecewise linear, which RK4 integrates
# exactly. From 0 with u = 1 and the 0.25 s period, x reaches 1 exactly at the end of step 4: the
# indicator has left its domain there, so the event is taken at that step's end and the next steps
# run at speed 2, bit for bit. From 2 with u = -1, x reaches 1 at t = 0.5 still inside the upper
# (closed) region: no event at that step's end; the next step leaves it at once and the bisection
# puts the event within 1e-15 of a sub-step after 0.5 (x(0.75) = 0.75 to that precision).

@pytest.fixture(scope="module")
def ramp_fmu(tmp_path_factory):
    return build_fmu("ramp_me", tmp_path_factory.mktemp("ramp"), wrapper="me")


def ramp_up(t: float) -> float:
    return t if t <= 1.0 else 1.0 + 2.0 * (t - 1.0)


def ramp_down(t: float) -> float:
    return 2.0 - 2.0 * t if t <= 0.5 else 1.0 - (t - 0.5)


def test_the_ramp_fmu_passes_fmpy_validate(ramp_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(ramp_fmu)) == []


@pytest.mark.parametrize("substeps", [1, 2])
def test_a_state_event_exactly_at_a_steps_end_is_taken_there_through_fmpy_as_natively(ramp_fmu, substeps):
    native = NativeFmuModelExchangePlant(ramp_fmu, "u", ("x",), (), substeps=substeps)
    with FmuModelExchangePlant(ramp_fmu, inputs=["u"], outputs=["x"], substeps=substeps) as plant:
        plant.reset({"x": 0.0})
        native.set_state(np.zeros(1))
        for i in range(1, 9):
            t = 0.25 * i
            x = plant.step(1.0)[0]
            assert x == ramp_up(t), (substeps, t)
            assert plant.events == (0 if t < 1.0 else 1), (substeps, t)
            assert native.step(1.0)[0] == x and native.events == plant.events
        assert native.last_event_time == 1.0
        plant.reset({"x": 2.0})
        native.set_state(np.array([2.0]))
        for i in range(1, 5):
            t = 0.25 * i
            x = plant.step(-1.0)[0]
            if t <= 0.5:
                assert x == ramp_down(t) and plant.events == 0, (substeps, t)
            else:
                assert abs(x - ramp_down(t)) <= 4e-15 and plant.events == 1, (substeps, t)
            assert native.step(-1.0)[0] == x and native.events == plant.events
        assert 0.5 < native.last_event_time <= 0.5 + 1e-15 * 0.25 / substeps + 1e-16


def test_a_state_event_at_a_steps_end_through_fmpys_cvode(ramp_fmu):
    """CVODE's x(1) is 1 to rounding only: the one event is taken at step 4's end or at once in step
    5, within its tolerance of t = 1; the trajectory is x(t) to the tolerance."""
    with FmuModelExchangePlant(ramp_fmu, inputs=["u"], outputs=["x"], solver="cvode") as plant:
        for start, u, exact, switch in ((0.0, 1.0, ramp_up, 1.0), (2.0, -1.0, ramp_down, 0.5)):
            plant.reset({"x": start})
            for i in range(1, 9):
                t = 0.25 * i
                assert abs(plant.step(u)[0] - exact(t)) < 1e-9, (start, t)
                if t != switch:
                    assert plant.events == (0 if t < switch else 1), (start, t)
