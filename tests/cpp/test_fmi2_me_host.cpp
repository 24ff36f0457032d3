// The native FMI 2.0 Model Exchange host (fmi2_me_host.hpp) on tests/fmus/pendulum_me, the
// DC-motor pendulum as an ME FMU, against the shipped co-simulation pendulum and an RK4 written
// here. The FMUs come from plants/CMakeLists.txt, extracted into the build tree.
#include "lspi/fmi2_me_host.hpp"
#include "lspi/fmi_host.hpp"

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace lspi;
namespace fs = std::filesystem;
using lspi_test::fmu_dir;
using lspi_test::kPi;
using lspi_test::vec2;
using lspi_test::message_of;

namespace {

using Names = std::vector<std::string>;

std::unique_ptr<FmuSimulator> cs_pendulum(const std::string& dir) {
  return std::make_unique<FmuSimulator>(dir, "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
}

std::unique_ptr<FmuModelExchangeSimulator> me_pendulum(const std::string& dir, int substeps = 1,
                                                       double step_size = 0.0) {
  return std::make_unique<FmuModelExchangeSimulator>(dir, "u", Names{"alpha", "alpha_dot"}, Names{}, step_size,
                                                     substeps);
}

// Eq. (36) with the ipsetup constants, written here: n RK4 sub-steps, then the wrap and the clip.
Vector derivative(const Vector& x, double u) {
  const double J = 1.91e-4, m = 0.055, g = 9.81, l = 0.042, b = 3e-6, K = 0.0536, R = 9.5;
  return vec2(x[1], (m * g * l * std::sin(x[0]) - b * x[1] - K * K / R * x[1] + K / R * u) / J);
}

Vector reference_step(Vector x, double u, double h, int n) {
  u = std::clamp(u, -3.0, 3.0);
  const double dt = h / n;
  for (int i = 0; i < n; ++i) {
    const Vector k1 = derivative(x, u);
    const Vector k2 = derivative(x + 0.5 * dt * k1, u);
    const Vector k3 = derivative(x + 0.5 * dt * k2, u);
    const Vector k4 = derivative(x + dt * k3, u);
    x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  x[0] = std::fmod(x[0] + kPi, 2.0 * kPi);
  if (x[0] < 0.0) x[0] += 2.0 * kPi;
  x[0] -= kPi;
  x[1] = std::clamp(x[1], -15.0 * kPi, 15.0 * kPi);
  return x;
}

// Bang-bang-ish voltages that swing the pendulum over the top, so that the angle is wrapped.
double input(int i) { return (i / 40) % 2 ? 3.0 : -3.0; }

}  // namespace

TEST(FmuModelExchangeHost, ReadsTheModelExchangeParts) {
  REQUIRE_FMU(dir, "pendulum_me");
  auto sim = me_pendulum(dir);
  EXPECT_EQ(sim->model_name(), "pendulum_me");
  EXPECT_EQ(sim->continuous_states(), 2u);
  EXPECT_EQ(sim->event_indicators(), 0u);
  EXPECT_EQ(sim->substeps(), 1);
  EXPECT_DOUBLE_EQ(sim->step_size(), 0.005);  // the DefaultExperiment stepSize
  EXPECT_EQ(sim->model_description().model_exchange_identifier, "pendulum_me");
  EXPECT_FALSE(sim->model_description().has_co_simulation);
  EXPECT_EQ(sim->model_description().derivative_indices, (std::vector<std::size_t>{14, 15}));
  EXPECT_TRUE(sim->model_description().completed_integrator_step_not_needed);
}

// The same equations and the same RK4 arithmetic (fmi2_cosim.c's rk4, the host's compiled without
// fused multiply-add), with the CS FMU's wrap-and-clip at the ME FMU's time events, one per period:
// the two FMUs give the same trajectories bit for bit, over the top and back.
TEST(FmuModelExchangeHost, ReproducesTheCoSimulationPendulumBitForBit) {
  REQUIRE_FMU(cs_dir, "dc_motor_pendulum");
  REQUIRE_FMU(me_dir, "pendulum_me");
  auto cs = cs_pendulum(cs_dir);
  auto me = me_pendulum(me_dir);
  for (const Vector& start : {vec2(-kPi + 0.2, 1.0), vec2(0.3, -20.0), vec2(-kPi, 0.0), vec2(3.1, 40.0)}) {
    cs->set_state(start);
    me->set_state(start);
    Vector a(2), b(2);
    bool wrapped = false;
    for (int i = 0; i < 600; ++i) {
      cs->step(input(i), a);
      me->step(input(i), b);
      ASSERT_EQ(a, b) << "step " << i << " from " << start.transpose();
      wrapped = wrapped || std::abs(a[0]) > 3.0;
    }
    EXPECT_TRUE(wrapped) << "the trajectory should pass the top (where the angle is wrapped)";
    EXPECT_EQ(me->events(), 600u);  // one time event per period
    EXPECT_NEAR(me->time(), 3.0, 1e-12);
    EXPECT_EQ(me->time(), cs->time());
  }
}

TEST(FmuModelExchangeHost, SubStepsAreRk4OfEquation36) {
  REQUIRE_FMU(dir, "pendulum_me");
  for (int n : {1, 3, 10}) {
    auto sim = me_pendulum(dir, n);
    Vector x = vec2(-kPi + 0.2, 1.0), next(2);
    sim->set_state(x);
    for (int i = 0; i < 200; ++i) {
      sim->step(input(i), next);
      x = reference_step(x, input(i), 0.005, n);
      ASSERT_TRUE(next.isApprox(x, 1e-12)) << "n = " << n << ", step " << i << ": " << next.transpose()
                                           << " vs " << x.transpose();
    }
  }
  // More sub-steps, a more accurate step: over 0.5 s, n = 1 differs from n = 20 more than n = 10 does.
  auto one = me_pendulum(dir, 1), ten = me_pendulum(dir, 10), twenty = me_pendulum(dir, 20);
  Vector a(2), b(2), c(2);
  for (auto* s : {one.get(), ten.get(), twenty.get()}) s->set_state(vec2(0.5, 0.0));
  for (int i = 0; i < 100; ++i) {
    one->step(0.0, a);
    ten->step(0.0, b);
    twenty->step(0.0, c);
  }
  EXPECT_GT((a - c).norm(), 10.0 * (b - c).norm());
}

// sample_period = half the step: every step has a time event in its middle, where the host
// shortens the sub-step, and one at its end; the result agrees with two sub-steps per period up to
// the rounding of the shortened step's length.
TEST(FmuModelExchangeHost, TimeEventsInsideAStepShortenTheSubStep) {
  REQUIRE_FMU(dir, "pendulum_me");
  auto split = me_pendulum(dir, 1), halves = me_pendulum(dir, 2);
  split->set_parameter("sample_period", 0.0025);
  halves->set_parameter("sample_period", 0.0025);
  split->set_state(vec2(2.9, 30.0));
  halves->set_state(vec2(2.9, 30.0));
  Vector a(2), b(2);
  for (int i = 0; i < 200; ++i) {
    split->step(input(i), a);
    halves->step(input(i), b);
    ASSERT_TRUE(a.isApprox(b, 1e-12)) << "step " << i << ": " << a.transpose() << " vs " << b.transpose();
  }
  EXPECT_EQ(split->events(), 400u);
  EXPECT_EQ(halves->events(), 400u);

  // sample_period = 0: no time events, so the angle is never wrapped.
  auto free_angle = me_pendulum(dir, 1);
  free_angle->set_parameter("sample_period", 0.0);
  free_angle->set_state(vec2(3.0, 40.0));
  for (int i = 0; i < 20; ++i) free_angle->step(3.0, a);
  EXPECT_GT(a[0], kPi);
  EXPECT_EQ(free_angle->events(), 0u);
}

// A tunable parameter changed mid-episode goes through event mode in ME and at once in CS: the same
// trajectories still.
TEST(FmuModelExchangeHost, TunableParametersChangeInEventMode) {
  REQUIRE_FMU(cs_dir, "dc_motor_pendulum");
  REQUIRE_FMU(me_dir, "pendulum_me");
  auto cs = cs_pendulum(cs_dir);
  auto me = me_pendulum(me_dir);
  cs->set_state(vec2(0.4, 0.0));
  me->set_state(vec2(0.4, 0.0));
  Vector a(2), b(2);
  for (int i = 0; i < 300; ++i) {
    if (i == 100) {
      cs->set_parameter("R", 12.0);
      me->set_parameter("R", 12.0);
    }
    cs->step(input(i), a);
    me->step(input(i), b);
    ASSERT_EQ(a, b) << "step " << i;
  }
  // Kept across episodes, as FmuSimulator keeps them.
  cs->set_state(vec2(0.4, 0.0));
  me->set_state(vec2(0.4, 0.0));
  cs->step(1.0, a);
  me->step(1.0, b);
  EXPECT_EQ(a, b);
}

TEST(FmuModelExchangeHost, ResetGivesTheSameTrajectoryAndStepAllocatesNothing) {
  REQUIRE_FMU(dir, "pendulum_me");
  auto sim = me_pendulum(dir, 4);
  const auto run = [&](Matrix& out) {
    sim->set_state(vec2(-kPi + 0.2, 1.0));
    Vector next(2);
    const long long before = lspi_test::heap_allocations();
    for (Index i = 0; i < out.cols(); ++i) {
      sim->step(input(static_cast<int>(i)), next);
      out.col(i) = next;
    }
    return lspi_test::heap_allocations() - before;
  };
  Matrix first(2, 400), second(2, 400);
  EXPECT_EQ(run(first), 0);
  EXPECT_EQ(run(second), 0);
  EXPECT_EQ(first, second);
}

TEST(FmuModelExchangeHost, BadArgumentsAreInvalidArgumentsNamingTheArgument) {
  REQUIRE_FMU(dir, "pendulum_me");
  const auto invalid = [&](const std::string& in, const Names& outs, const Names& starts, double h, int n) {
    try {
      FmuModelExchangeSimulator sim(dir, in, outs, starts, h, n);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("(no InvalidArgument)");
  };
  const Names outs{"alpha", "alpha_dot"};
  std::string m = invalid("u", outs, {}, 0.0, -1);
  EXPECT_NE(m.find("substeps"), std::string::npos) << m;
  EXPECT_NE(m.find("got -1"), std::string::npos) << m;
  m = invalid("u", outs, {}, 0.0, 0);
  EXPECT_NE(m.find("substeps"), std::string::npos) << m;
  m = invalid("v", outs, {}, 0.0, 1);
  EXPECT_NE(m.find("'v'"), std::string::npos) << m;
  EXPECT_NE(m.find("(its inputs: u (Real))"), std::string::npos) << m;
  m = invalid("u", {"alpha", "theta"}, {}, 0.0, 1);
  EXPECT_NE(m.find("state_outputs"), std::string::npos) << m;
  EXPECT_NE(m.find("'theta'"), std::string::npos) << m;
  m = invalid("u", outs, {"alpha", "der(alpha)"}, 0.0, 1);  // a local: not a start variable
  EXPECT_NE(m.find("state_start_parameters"), std::string::npos) << m;
  m = invalid("u", outs, {}, -0.005, 1);
  EXPECT_NE(m.find("step_size"), std::string::npos) << m;

  auto sim = me_pendulum(dir);
  EXPECT_THROW(sim->set_parameter("alpha", 1.0), InvalidArgument);
  EXPECT_THROW(sim->set_state(Vector::Zero(3)), InvalidArgument);
  sim->set_state(vec2(0.0, 0.0));
  Vector next(2), wrong(3);
  EXPECT_THROW(sim->step(0.0, wrong), InvalidArgument);
  EXPECT_THROW(sim->step(std::nan(""), next), InvalidArgument);
}

TEST(FmuModelExchangeHost, TheWrongInterfaceIsAnFmuError) {
  REQUIRE_FMU(cs_dir, "dc_motor_pendulum");
  REQUIRE_FMU(me_dir, "pendulum_me");
  std::string m = message_of([&] { me_pendulum(cs_dir); });
  EXPECT_NE(m.find("no ModelExchange element (the FMU is Co-Simulation only: use FmuSimulator)"), std::string::npos)
      << m;
  EXPECT_NE(m.find("FmuModelExchangeSimulator runs FMI 2.0 Model Exchange FMUs"), std::string::npos) << m;
  m = message_of([&] { FmuSimulator cs(me_dir, "u", {"alpha", "alpha_dot"}, {}); });
  EXPECT_NE(m.find("no CoSimulation element (the FMU is Model Exchange only)"), std::string::npos) << m;
}

TEST(FmuModelExchangeHost, FailedCallsAreFmuErrorsNamingFmuCallAndTime) {
  REQUIRE_FMU(dir, "pendulum_me");
  auto sim = me_pendulum(dir);
  Vector next(2);
  std::string m = message_of([&] { sim->step(0.0, next); });
  EXPECT_NE(m.find("call set_state first"), std::string::npos) << m;

  // A state that overflows: the FMU refuses it in fmi2SetContinuousStates during the first step.
  sim->set_parameter("J", 1e-320);
  sim->set_state(vec2(0.5, 0.0));
  m = message_of([&] { sim->step(3.0, next); });
  EXPECT_NE(m.find("FMU 'pendulum_me'"), std::string::npos) << m;
  EXPECT_NE(m.find("fmi2SetContinuousStates returned fmi2Error at t = 0"), std::string::npos) << m;
  EXPECT_NE(m.find("The FMU logged: fmi2SetContinuousStates"), std::string::npos) << m;
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  EXPECT_FALSE(sim->initialized());
  m = message_of([&] { sim->step(0.0, next); });
  EXPECT_NE(m.find("an FMI call failed"), std::string::npos) << m;

  // set_state recovers (fmi2Reset); the reference values give the reference step again.
  sim->set_parameter("J", 1.91e-4);
  sim->set_state(vec2(0.2, 0.0));
  sim->step(0.0, next);
  EXPECT_TRUE(next.isApprox(reference_step(vec2(0.2, 0.0), 0.0, 0.005, 1), 1e-12)) << next.transpose();
}

// The car on the hill (tests/fmus/car_me): H'' jumps at p = 0, the ME FMU's event indicator
// changes sign there, and the host locates the change by the CS wrapper's bisection and restarts
// RK4 across it, so the ME car with 10 sub-steps reproduces the CS car (n_substeps = 10).
TEST(FmuModelExchangeHost, StateEventsAreLocatedAsTheCoSimulationWrapperLocatesSwitches) {
  REQUIRE_FMU(cs_dir, "car_on_hill");
  REQUIRE_FMU(me_dir, "car_me");
  FmuSimulator cs(cs_dir, "u", {"p", "p_dot"}, {"p0", "p_dot0"});
  FmuModelExchangeSimulator me(me_dir, "u", {"p", "p_dot"}, {}, 0.0, 10);
  EXPECT_EQ(me.event_indicators(), 1u);
  EXPECT_DOUBLE_EQ(me.step_size(), 0.1);
  std::uint64_t crossings = 0;
  for (const Vector& start : {vec2(-0.1, 1.5), vec2(0.2, -1.0), vec2(-0.5, 0.0), vec2(0.05, 0.3)}) {
    cs.set_state(start);
    me.set_state(start);
    Vector a(2), b(2);
    for (int i = 0; i < 60; ++i) {
      const double u = (i / 5) % 2 ? 4.0 : -4.0;
      cs.step(u, a);
      me.step(u, b);
      ASSERT_EQ(a, b) << "step " << i << " from " << start.transpose();
    }
    crossings += me.events();
  }
  EXPECT_GT(crossings, 4u);  // the trajectories cross p = 0, each time a state event
}

// A state event exactly on a communication point (tests/fmus/ramp_me: x' = u below x_switch = 1,
// 2u at or above it, so x(t) is piecewise linear and RK4 exact). From x = 0 with u = 1 and a
// 0.25 s period, x reaches 1 at the end of step 4: the indicator has left its domain there, so the
// event is taken at that step's end (t = 1 exactly, no sliver of a step), and the next steps run
// at speed 2, bit for bit x(t) = 1 + 2 (t - 1). From x = 2 with u = -1, x reaches 1 at t = 0.5
// still in the upper (closed) region: no event at that step's end; the next step leaves it at once
// and the bisection puts the event within 1e-15 of a sub-step after t = 0.5, so x(0.75) = 0.75 to
// that precision. The same with 2 sub-steps, whose boundaries include the event.
TEST(FmuModelExchangeHost, AStateEventExactlyAtAStepsEndIsTakenThereOrJustAfterAsItsDomainSays) {
  REQUIRE_FMU(dir, "ramp_me");
  for (const int n : {1, 2}) {
    FmuModelExchangeSimulator sim(dir, "u", {"x"}, {}, 0.0, n);
    ASSERT_EQ(sim.event_indicators(), 1u);
    ASSERT_EQ(sim.step_size(), 0.25);
    Vector x(1);
    sim.set_state(Vector::Zero(1));
    for (int i = 1; i <= 8; ++i) {
      sim.step(1.0, x);
      const double t = 0.25 * i;
      EXPECT_EQ(x[0], t <= 1.0 ? t : 1.0 + 2.0 * (t - 1.0)) << "n " << n << " t " << t;
      EXPECT_EQ(sim.time(), t);
      EXPECT_EQ(sim.events(), t < 1.0 ? 0u : 1u) << "n " << n << " t " << t;
    }
    EXPECT_EQ(sim.last_event_time(), 1.0);

    sim.set_state(Vector::Constant(1, 2.0));
    for (int i = 1; i <= 4; ++i) {
      sim.step(-1.0, x);
      const double t = 0.25 * i;
      const double expected = t <= 0.5 ? 2.0 - 2.0 * t : 1.0 - (t - 0.5);
      if (t <= 0.5) {
        EXPECT_EQ(x[0], expected) << "n " << n << " t " << t;
        EXPECT_EQ(sim.events(), 0u);
      } else {
        EXPECT_NEAR(x[0], expected, 4e-15) << "n " << n << " t " << t;
        EXPECT_EQ(sim.events(), 1u);
      }
      EXPECT_EQ(sim.time(), t);
    }
    EXPECT_GT(sim.last_event_time(), 0.5);
    EXPECT_LE(sim.last_event_time(), 0.5 + 1e-15 * 0.25 / n + 1e-16);
  }
#ifdef LSPI_WITH_CVODE
  // CVODE stops at every communication point and finds the indicator's root; its x(1) is 1 to
  // rounding (measured: 1 - 4e-16), so the one event is taken at step 4's end or at once in step
  // 5, within its tolerance of t = 1, and the trajectory is x(t) to that tolerance.
  MeSolverOptions cvode;
  cvode.solver = MeSolver::cvode;
  FmuModelExchangeSimulator sim(dir, "u", {"x"}, {}, 0.0, cvode);
  Vector x(1);
  sim.set_state(Vector::Zero(1));
  for (int i = 1; i <= 8; ++i) {
    sim.step(1.0, x);
    const double t = 0.25 * i;
    EXPECT_NEAR(x[0], t <= 1.0 ? t : 1.0 + 2.0 * (t - 1.0), 1e-9) << "cvode t " << t;
    if (t != 1.0) EXPECT_EQ(sim.events(), t < 1.0 ? 0u : 1u) << "cvode t " << t;
  }
  EXPECT_NEAR(sim.last_event_time(), 1.0, 1e-9);
  sim.set_state(Vector::Constant(1, 2.0));
  for (int i = 1; i <= 4; ++i) {
    sim.step(-1.0, x);
    const double t = 0.25 * i;
    EXPECT_NEAR(x[0], t <= 0.5 ? 2.0 - 2.0 * t : 1.0 - (t - 0.5), 1e-9) << "cvode t " << t;
    if (t != 0.5) EXPECT_EQ(sim.events(), t < 0.5 ? 0u : 1u) << "cvode t " << t;
  }
  EXPECT_NEAR(sim.last_event_time(), 0.5, 1e-9);
#endif
}
