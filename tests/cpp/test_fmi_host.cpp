// The native FMI 2.0 host (fmi_host.hpp) and its model-description reader, against the plant
// FMUs of plants/ (extracted into the build tree by tests/cpp/CMakeLists.txt) and against an RK4
// of the pendulum written here from eq. (36). Without the plants the FMU tests skip themselves.
#include "lspi/agents.hpp"
#include "lspi/fmi2_me_host.hpp"
#include "lspi/fmi2_me_vector_host.hpp"
#include "lspi/fmi3_host.hpp"
#include "lspi/fmi_host.hpp"
#include "lspi/fmi_vector_host.hpp"
#include "lspi/learning.hpp"
#include "lspi/model_description.hpp"
#include "lspi/task.hpp"
#include "lspi/two_link_arm_task.hpp"
#include "lspi/vector_environment.hpp"

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <dlfcn.h>
#include <unistd.h>

using namespace lspi;
namespace fs = std::filesystem;

namespace {

using lspi_test::fmu_dir;
using lspi_test::kPi;
using lspi_test::message_of;
using lspi_test::scratch;
using lspi_test::vec2;
using lspi_test::write;

std::unique_ptr<FmuSimulator> pendulum(const std::string& dir, double step_size = 0.0) {
  return std::make_unique<FmuSimulator>(dir, "u", std::vector<std::string>{"alpha", "alpha_dot"},
                                        std::vector<std::string>{"alpha0", "alpha_dot0"}, step_size);
}

// Eq. (36) with the ipsetup constants (GUIDE 3), one RK4 step, then the FMU's wrap and clip.
Vector pendulum_derivative(const Vector& x, double u) {
  const double J = 1.91e-4, m = 0.055, g = 9.81, l = 0.042, b = 3e-6, K = 0.0536, R = 9.5;
  return vec2(x[1], (m * g * l * std::sin(x[0]) - b * x[1] - K * K / R * x[1] + K / R * u) / J);
}

Vector pendulum_rk4(const Vector& x, double u, double h) {
  u = std::clamp(u, -3.0, 3.0);
  const Vector k1 = pendulum_derivative(x, u);
  const Vector k2 = pendulum_derivative(x + 0.5 * h * k1, u);
  const Vector k3 = pendulum_derivative(x + 0.5 * h * k2, u);
  const Vector k4 = pendulum_derivative(x + h * k3, u);
  Vector next = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  next[0] = std::fmod(next[0] + kPi, 2.0 * kPi);
  if (next[0] < 0.0) next[0] += 2.0 * kPi;
  next[0] -= kPi;
  next[1] = std::clamp(next[1], -15.0 * kPi, 15.0 * kPi);
  return next;
}

}  // namespace

// --- model description reader -------------------------------------------------------------

TEST(ModelDescription, ReadsTheElementsTheHostNeedsAndNothingElse) {
  const std::string xml = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- a comment with <ScalarVariable name="fake" valueReference="9"> inside -->
<fmiModelDescription fmiVersion="2.0" modelName="a &amp; b" guid='{x&lt;y}' numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ab" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions><SimpleType name="T"><Real unit="m"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stepSize=" +2.5e-3 "/>
  <VendorAnnotations><Tool name="t"><ModelVariables><ScalarVariable name="no"/></ModelVariables></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="4294967295" causality="parameter" variability="fixed">
      <Real start="-1.5&#10;"/>
      <Annotations><Tool name="t"><Integer start="3"/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="n&#x41;" valueReference="1"><Integer/></ScalarVariable>
    <ScalarVariable name="s" valueReference="2" causality="input"><String start="&quot;hi&quot;"/></ScalarVariable>
  </ModelVariables>
  <![CDATA[ <ScalarVariable> ]]>
</fmiModelDescription>
)";
  const ModelDescription md = parse_model_description(xml, "test.xml");
  EXPECT_EQ(md.fmi_version, "2.0");
  EXPECT_EQ(md.model_name, "a & b");
  EXPECT_EQ(md.guid, "{x<y}");
  EXPECT_TRUE(md.has_co_simulation);
  EXPECT_FALSE(md.has_model_exchange);
  EXPECT_EQ(md.model_identifier, "ab");
  ASSERT_TRUE(md.default_step_size.has_value());
  EXPECT_DOUBLE_EQ(*md.default_step_size, 2.5e-3);
  ASSERT_EQ(md.variables.size(), 3u);
  const ScalarVariable& x = md.variables[0];
  EXPECT_EQ(x.name, "x");
  EXPECT_EQ(x.value_reference, 4294967295u);
  EXPECT_EQ(x.causality, "parameter");
  EXPECT_EQ(x.variability, "fixed");
  EXPECT_EQ(x.type, VariableType::Real);  // the Integer inside Annotations is not its type
  ASSERT_TRUE(x.start.has_value());
  EXPECT_EQ(*x.start, "-1.5\n");  // a character reference survives attribute normalisation
  const ScalarVariable* n = md.find("nA");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->type, VariableType::Integer);
  EXPECT_EQ(n->causality, "local");  // FMI 2.0 defaults
  EXPECT_EQ(n->variability, "continuous");
  EXPECT_FALSE(n->start.has_value());
  EXPECT_EQ(*md.find("s")->start, "\"hi\"");
  EXPECT_EQ(md.find("fake"), nullptr);
  EXPECT_EQ(md.find("no"), nullptr);
}

// A variable's declaredType gives the min and max it does not declare itself (FMI 2.0 2.2.3):
// the integer input checks (discrete_values.hpp) then see the type's range.
TEST(ModelDescription, AVariableTakesTheBoundsOfItsDeclaredTypeWhereItHasNone) {
  const auto parse = [](const std::string& variables) {
    return parse_model_description(R"(<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
  <TypeDefinitions>
    <SimpleType name="Gear"><Integer min="-2" max="5"/></SimpleType>
    <SimpleType name="Open"><Integer/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>)" + variables + "</ModelVariables></fmiModelDescription>", "t.xml");
  };
  const ModelDescription md = parse(R"(
    <ScalarVariable name="g" valueReference="1" causality="input"><Integer declaredType="Gear" start="0"/></ScalarVariable>
    <ScalarVariable name="h" valueReference="2" causality="input"><Integer declaredType="Gear" max="3"/></ScalarVariable>
    <ScalarVariable name="o" valueReference="3" causality="input"><Integer declaredType="Open"/></ScalarVariable>)");
  EXPECT_EQ(md.find("g")->min.value_or("none"), "-2");
  EXPECT_EQ(md.find("g")->max.value_or("none"), "5");
  EXPECT_EQ(md.find("h")->min.value_or("none"), "-2");  // the type's
  EXPECT_EQ(md.find("h")->max.value_or("none"), "3");   // its own wins
  EXPECT_FALSE(md.find("o")->min.has_value());
  const std::string unknown = message_of([&] {
    parse(R"(<ScalarVariable name="u" valueReference="4"><Integer declaredType="Nope"/></ScalarVariable>)");
  });
  EXPECT_NE(unknown.find("'u' has declaredType 'Nope', which no SimpleType"), std::string::npos) << unknown;
  // A SimpleType of another type is refused (its min and max would mean another thing).
  const std::string mismatch = message_of([&] {
    parse(R"(<ScalarVariable name="r" valueReference="4"><Real declaredType="Gear"/></ScalarVariable>)");
  });
  EXPECT_NE(mismatch.find("'r' (Real) has declaredType 'Gear', a SimpleType of type Integer"), std::string::npos)
      << mismatch;
  const std::string twice = message_of([&] {
    parse_model_description(R"(<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><TypeDefinitions>
      <SimpleType name="T"><Real/><Integer/></SimpleType></TypeDefinitions><ModelVariables/></fmiModelDescription>)",
                            "t.xml");
  });
  EXPECT_NE(twice.find("SimpleType 'T' has two type elements"), std::string::npos) << twice;
}

TEST(ModelDescription, RejectsMalformedDocumentsWithFileAndLine) {
  const auto error = [](const std::string& xml) {
    return message_of([&] { parse_model_description(xml, "bad.xml"); });
  };
  const std::string root = R"(<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">)";
  EXPECT_NE(error(root + "\n<ModelVariables>\n</fmiModelDescription>").find("bad.xml:3: end tag </fmiModelDescription> does not match <ModelVariables>"), std::string::npos);
  EXPECT_NE(error(root).find("ends inside <fmiModelDescription>"), std::string::npos);
  EXPECT_NE(error(R"(<fmiModelDescription modelName="m" guid="g"/>)").find("no fmiVersion attribute"), std::string::npos);
  EXPECT_NE(error("<other/>").find("expected <fmiModelDescription>"), std::string::npos);
  EXPECT_NE(error(root + "<!-- open").find("unterminated comment"), std::string::npos);
  EXPECT_NE(error(root + "<CoSimulation modelIdentifier=x/>").find("quoted value"), std::string::npos);
  EXPECT_NE(error(root + "<CoSimulation a=\"1\" a=\"2\"/>").find("given twice"), std::string::npos);
  EXPECT_NE(error(root + "<CoSimulation modelIdentifier=\"&nbsp;\"/>").find("unknown entity &nbsp;"), std::string::npos);
  const std::string vars = root + "<ModelVariables>";
  EXPECT_NE(error(vars + R"(<ScalarVariable name="a"><Real/></ScalarVariable>)").find("no valueReference"), std::string::npos);
  EXPECT_NE(error(vars + R"(<ScalarVariable name="a" valueReference="-1"><Real/></ScalarVariable>)").find("not an unsigned 32-bit integer"), std::string::npos);
  EXPECT_NE(error(vars + R"(<ScalarVariable name="a" valueReference="1"/>)").find("'a' has no type element"), std::string::npos);
  EXPECT_NE(error(vars + R"(<ScalarVariable name="a" valueReference="1"><Real/><Real/></ScalarVariable>)").find("two type elements"), std::string::npos);
  EXPECT_NE(error(vars + R"(<ScalarVariable name="a" valueReference="1"><Real/></ScalarVariable><ScalarVariable name="a" valueReference="2"><Real/></ScalarVariable>)").find("two ScalarVariables are called 'a'"), std::string::npos);
  EXPECT_NE(error(root + R"(<DefaultExperiment stepSize="fast"/>)").find("stepSize 'fast'"), std::string::npos);
  EXPECT_THROW(read_model_description("/nonexistent/modelDescription.xml"), ModelDescriptionError);
}

TEST(ModelDescription, ReadsThePendulumFmu) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  const ModelDescription md = read_model_description(dir + "/modelDescription.xml");
  EXPECT_EQ(md.model_identifier, "dc_motor_pendulum");
  EXPECT_EQ(md.variables.size(), 15u);
  EXPECT_DOUBLE_EQ(md.default_step_size.value_or(0.0), 0.005);
  const ScalarVariable* alpha0 = md.find("alpha0");
  ASSERT_NE(alpha0, nullptr);
  EXPECT_EQ(alpha0->value_reference, 9u);
  EXPECT_EQ(alpha0->variability, "fixed");
  EXPECT_EQ(md.find("n_substeps")->type, VariableType::Integer);
  EXPECT_EQ(md.find("alpha")->causality, "output");
}

// --- the host on the pendulum ---------------------------------------------------------------

TEST(FmuHost, OneStepMatchesRk4OfEquation36) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  EXPECT_EQ(sim->state_dim(), 2);
  EXPECT_DOUBLE_EQ(sim->step_size(), 0.005);
  EXPECT_EQ(sim->model_name(), "dc_motor_pendulum");
  Vector next(2);
  for (const Vector& x : {vec2(-kPi, 0.0), vec2(0.3, -2.0), vec2(3.1, 40.0), vec2(-1.0, -47.0)})
    for (double u : {-3.0, 0.0, 1.7, 5.0}) {
      sim->set_state(x);
      EXPECT_EQ(sim->time(), 0.0);
      sim->step(u, next);
      const Vector expected = pendulum_rk4(x, u, 0.005);
      EXPECT_NEAR(next[0], expected[0], 1e-13 * (1.0 + std::abs(expected[0]))) << x.transpose() << " u " << u;
      EXPECT_NEAR(next[1], expected[1], 1e-12 * (1.0 + std::abs(expected[1]))) << x.transpose() << " u " << u;
      EXPECT_DOUBLE_EQ(sim->time(), 0.005);
    }
}

TEST(FmuHost, KnownPhysics) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  Vector next(2);
  // Upright at rest with no voltage is an equilibrium: sin(0) = 0 exactly.
  sim->set_state(vec2(0.0, 0.0));
  for (int i = 0; i < 200; ++i) {
    sim->step(0.0, next);
    ASSERT_EQ(next[0], 0.0);
    ASSERT_EQ(next[1], 0.0);
  }
  EXPECT_NEAR(sim->time(), 1.0, 1e-12);
  // From rest at alpha = 0.1, the Taylor series in h: alpha'' = a = m g l sin(0.1) / J and
  // alpha''' = -c a / J with the damping c = b + K^2 / R, so alpha(h) = 0.1 + a h^2 / 2 + O(h^3)
  // (next term about 4e-7) and alpha'(h) = a h (1 - c h / (2 J)) + O(h^3) (about 5e-4 relative).
  const double h = 0.005, a = 0.055 * 9.81 * 0.042 * std::sin(0.1) / 1.91e-4;
  const double c = 3e-6 + 0.0536 * 0.0536 / 9.5;
  sim->set_state(vec2(0.1, 0.0));
  sim->step(0.0, next);
  EXPECT_NEAR(next[0], 0.1 + 0.5 * a * h * h, 1e-6);
  EXPECT_NEAR(next[1], a * h * (1.0 - c * h / (2.0 * 1.91e-4)), 1e-3 * a * h);
  // The input saturates at 3 V, and a positive voltage accelerates alpha.
  Vector at3(2), at9(2);
  sim->set_state(vec2(-kPi, 0.0));
  sim->step(3.0, at3);
  sim->set_state(vec2(-kPi, 0.0));
  sim->step(9.0, at9);
  EXPECT_EQ(at3, at9);
  EXPECT_GT(at3[1], 0.0);
}

TEST(FmuHost, ResetGivesTheSameTrajectoryBitForBit) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  const auto run = [&](Matrix& out) {
    sim->set_state(vec2(-kPi + 0.2, 1.0));
    Vector next(2);
    for (Index i = 0; i < out.cols(); ++i) {
      sim->step(3.0 * std::sin(0.05 * static_cast<double>(i)), next);
      out.col(i) = next;
    }
  };
  Matrix first(2, 300), second(2, 300);
  run(first);
  EXPECT_NEAR(sim->time(), 1.5, 1e-12);
  run(second);
  EXPECT_EQ(first, second);
  // A second instance of the same FMU (same library, two instances) agrees as well.
  auto other = pendulum(dir);
  std::swap(sim, other);
  run(second);
  EXPECT_EQ(first, second);
}

TEST(FmuHost, StepAllocatesNothing) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  sim->set_state(vec2(1.0, 0.0));
  Vector next(2);
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 1000; ++i) sim->step(i % 2 ? 3.0 : -3.0, next);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
}

TEST(FmuHost, ParametersAreKeptAcrossEpisodes) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  Vector base(2), heavy(2), again(2);
  sim->set_state(vec2(0.5, 0.0));
  sim->step(0.0, base);
  sim->set_parameter("J", 2 * 1.91e-4);  // tunable: now, and again after every fmi2Reset
  sim->set_state(vec2(0.5, 0.0));
  sim->step(0.0, heavy);
  sim->set_state(vec2(0.5, 0.0));
  sim->step(0.0, again);
  EXPECT_EQ(heavy, again);
  EXPECT_NEAR(heavy[1], 0.5 * base[1], 5e-3 * base[1]);  // alpha'' is proportional to 1/J
}

TEST(FmuHost, CarOnTheHill) {
  REQUIRE_FMU(dir, "car_on_hill");
  FmuSimulator car(dir, "u", {"p", "p_dot"}, {"p0", "p_dot0"});
  EXPECT_DOUBLE_EQ(car.step_size(), 0.1);
  Vector next(2);
  car.set_state(vec2(-0.5, 0.0));  // the bottom of the valley: H'(-0.5) = 0
  car.step(0.0, next);
  EXPECT_EQ(next, vec2(-0.5, 0.0));
  car.step(4.0, next);
  EXPECT_GT(next[0], -0.5);
  EXPECT_GT(next[1], 0.0);
}

// --- errors ----------------------------------------------------------------------------------

// Issue 12: the pendulum exported as most tools do (tests/fmus/pendulum_start_values: the states
// are outputs with initial="exact" start values, no start parameters) is reset to any state
// through those start values, and gives the shipped pendulum's trajectories bit for bit.
TEST(FmuHost, StatesSetThroughTheirStartValuesGiveTheSameTrajectories) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  REQUIRE_FMU(styled, "pendulum_start_values");
  auto shipped = pendulum(dir);
  FmuSimulator by_start_values(styled, "u", {"alpha", "alpha_dot"}, {});
  EXPECT_EQ(by_start_values.state_start_parameters(), (std::vector<std::string>{"alpha", "alpha_dot"}));
  FmuSimulator named(styled, "u", {"alpha", "alpha_dot"}, {"alpha", "alpha_dot"});
  for (const Vector& start : {vec2(-kPi + 0.2, 1.0), vec2(0.3, -20.0), vec2(-kPi, 0.0)}) {
    shipped->set_state(start);
    by_start_values.set_state(start);
    named.set_state(start);
    Vector a(2), b(2), c(2);
    for (int i = 0; i < 200; ++i) {
      const double u = 3.0 * std::sin(0.05 * i);
      shipped->step(u, a);
      by_start_values.step(u, b);
      named.step(u, c);
      ASSERT_EQ(a, b) << "step " << i;
      ASSERT_EQ(a, c) << "step " << i;
    }
  }
}

// An autonomous plant (tests/fmus/pendulum_free: no input) with input "": the action is ignored and
// the trajectories are the shipped pendulum's under u = 0, bit for bit.
TEST(FmuHost, APlantWithoutInputRunsOnItsOwn) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  REQUIRE_FMU(free_dir, "pendulum_free");
  auto shipped = pendulum(dir);
  FmuSimulator free_running(free_dir, "", {"alpha", "alpha_dot"}, {});
  EXPECT_EQ(free_running.input(), "");
  shipped->set_state(vec2(-kPi + 0.3, 2.0));
  free_running.set_state(vec2(-kPi + 0.3, 2.0));
  Vector a(2), b(2);
  for (int i = 0; i < 300; ++i) {
    shipped->step(0.0, a);
    free_running.step(3.0 * i, b);  // whatever the action: there is no input to carry it
    ASSERT_EQ(a, b) << "step " << i;
  }
}

TEST(FmuHost, BadNamesAreInvalidArguments) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  using Names = std::vector<std::string>;
  const Names outs{"alpha", "alpha_dot"}, starts{"alpha0", "alpha_dot0"};
  const auto invalid = [&](const std::string& input, const Names& o, const Names& s, double h = 0.0) {
    try {
      FmuSimulator sim(dir, input, o, s, h);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("(no InvalidArgument)");
  };
  std::string m = invalid("v", outs, starts);
  EXPECT_NE(m.find("'v'"), std::string::npos) << m;
  EXPECT_NE(m.find("dc_motor_pendulum"), std::string::npos) << m;
  EXPECT_NE(m.find("Real, Integer or Boolean input of"), std::string::npos) << m;
  EXPECT_NE(m.find("(its inputs: u (Real))"), std::string::npos) << m;
  m = invalid("alpha", outs, starts);
  EXPECT_NE(m.find("'alpha' has causality output"), std::string::npos) << m;
  m = invalid("u", {"alpha", "u"}, starts);
  EXPECT_NE(m.find("'u' has causality input"), std::string::npos) << m;
  m = invalid("u", outs, {"alpha0", "n_substeps"});
  EXPECT_NE(m.find("'n_substeps' is of type Integer"), std::string::npos) << m;
  m = invalid("u", outs, {"alpha0"});
  EXPECT_NE(m.find("one start variable per state output"), std::string::npos) << m;
  m = invalid("u", outs, {"alpha", "alpha_dot"});  // calculated outputs: their start cannot be set
  EXPECT_NE(m.find("initial=\"calculated\""), std::string::npos) << m;
  m = invalid("u", outs, {});  // the outputs' own start values: not settable here either
  EXPECT_NE(m.find("'alpha' has causality output"), std::string::npos) << m;
  m = invalid("u", {"alpha", "alpha"}, starts);
  EXPECT_NE(m.find("twice"), std::string::npos) << m;
  m = invalid("u", outs, starts, -0.005);
  EXPECT_NE(m.find("step_size"), std::string::npos) << m;

  auto sim = pendulum(dir);
  EXPECT_THROW(sim->set_parameter("alpha", 1.0), InvalidArgument);
  EXPECT_THROW(sim->set_parameter("nope", 1.0), InvalidArgument);
  EXPECT_THROW(sim->set_parameter("R", std::nan("")), InvalidArgument);
  EXPECT_THROW(sim->set_state(Vector::Zero(3)), InvalidArgument);
  sim->set_state(vec2(0.0, 0.0));
  Vector next(2), wrong(3);
  EXPECT_THROW(sim->step(0.0, wrong), InvalidArgument);
  EXPECT_THROW(sim->step(std::nan(""), next), InvalidArgument);
}

TEST(FmuHost, RejectedCallsAreFmuErrorsNamingCallAndTime) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  Vector next(2);
  std::string m = message_of([&] { sim->step(0.0, next); });
  EXPECT_NE(m.find("call set_state first"), std::string::npos) << m;

  // R must be > 0: the FMU refuses the value in fmi2SetReal and logs why.
  try {
    sim->set_parameter("R", 0.0);
    ADD_FAILURE() << "no FmuError";
  } catch (const FmuError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("FMU 'dc_motor_pendulum'"), std::string::npos) << m;
  EXPECT_NE(m.find("fmi2SetReal returned fmi2Error at t = 0 s"), std::string::npos) << m;
  EXPECT_NE(m.find("setting R = 0"), std::string::npos) << m;
  EXPECT_NE(m.find("The FMU logged: fmi2SetReal: value 0 for 'R' is outside its range"), std::string::npos) << m;

  // The instance recovers with set_state (fmi2Reset); the refused value was not kept.
  sim->set_state(vec2(0.2, 0.0));
  sim->step(0.0, next);
  EXPECT_TRUE(next.isApprox(pendulum_rk4(vec2(0.2, 0.0), 0.0, 0.005), 1e-12)) << next.transpose();

  // A step whose state is no longer finite: fmi2DoStep fails at t = 0.005 s.
  sim->set_parameter("J", 1e-320);
  try {
    sim->step(0.0, next);
    ADD_FAILURE() << "no FmuError";
  } catch (const FmuError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("fmi2DoStep returned fmi2Error at t = 0.005 s (step size 0.005 s)"), std::string::npos) << m;
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  EXPECT_FALSE(sim->initialized());
  m = message_of([&] { sim->step(0.0, next); });
  EXPECT_NE(m.find("an FMI call failed"), std::string::npos) << m;
  sim->set_parameter("J", 1.91e-4);
  sim->set_state(vec2(0.2, 0.0));
  sim->step(0.0, next);
  EXPECT_TRUE(next.isApprox(pendulum_rk4(vec2(0.2, 0.0), 0.0, 0.005), 1e-12)) << next.transpose();
}

TEST(FmuHost, BrokenFmuFoldersAreFmuErrors) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  const auto open = [](const fs::path& folder) {
    try {
      FmuSimulator sim(folder.string(), "u", {"alpha", "alpha_dot"}, {"alpha0", "alpha_dot0"});
    } catch (const FmuError& e) {
      return std::string(e.what());
    }
    return std::string("(no FmuError)");
  };
  std::string m = open("/nonexistent/fmu");
  EXPECT_NE(m.find("no such directory"), std::string::npos) << m;

  const fs::path root = scratch("broken");
  m = open(root);
  EXPECT_NE(m.find("no modelDescription.xml"), std::string::npos) << m;

  std::ifstream in(dir + "/modelDescription.xml");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write(root / "modelDescription.xml", xml);
  m = open(root);
  EXPECT_NE(m.find("no binary"), std::string::npos) << m;
  EXPECT_NE(m.find("binaries/linux64/dc_motor_pendulum.so"), std::string::npos) << m;

  std::string v3 = xml;
  v3.replace(v3.find("fmiVersion=\"2.0\""), 16, "fmiVersion=\"3.0\"");
  write(root / "modelDescription.xml", v3);
  m = open(root);
  EXPECT_NE(m.find("FMI version '3.0' is not supported"), std::string::npos) << m;

  std::string me = xml;
  const auto cs = me.find("<CoSimulation");
  me.replace(cs, 13, "<ModelExchange");
  write(root / "modelDescription.xml", me);
  m = open(root);
  EXPECT_NE(m.find("no CoSimulation element (the FMU is Model Exchange only)"), std::string::npos) << m;

  write(root / "modelDescription.xml", xml.substr(0, xml.size() / 2));
  m = open(root);
  EXPECT_NE(m.find("invalid model description"), std::string::npos) << m;

#ifdef LSPI_TEST_NOT_AN_FMU
  // A shared library that exports fmi2GetVersion and nothing else of FMI.
  write(root / "modelDescription.xml", xml);
  fs::create_directories(root / "binaries/linux64");
  fs::copy_file(LSPI_TEST_NOT_AN_FMU, root / "binaries/linux64/dc_motor_pendulum.so");
  m = open(root);
  EXPECT_NE(m.find("does not export fmi2Instantiate"), std::string::npos) << m;
#endif
  fs::remove_all(root);
}

// --- which FMI functions the host calls after a failure (the fake FMU of fake_fmu.c) --------
//
// FMI 2.0.x, section 2.1.3: after fmi2Error "the simulation cannot be continued with this FMU
// instance" (fmi2Reset or fmi2FreeInstance may follow); after fmi2Fatal "it is not possible to call
// any other function for any of the FMU instances". The state tables agree: fmi2FreeInstance is
// allowed in every state except fatal (and an asynchronous step in progress), fmi2Terminate not in
// the error state. These tests need no plant: they run everywhere, and the first one shows that
// the counts see the host's calls at all.

#ifdef LSPI_TEST_FAKE_FMU
namespace {

// A fresh FMU folder around the fake library, and the library's call counts.
class FakeFmu {
 public:
  explicit FakeFmu(const std::string& name) : dir_(scratch(name)) {
    write(dir_ / "modelDescription.xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fake" guid="{fake}">
  <CoSimulation modelIdentifier="fake_fmu"/>
  <DefaultExperiment stepSize="0.5"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="2" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="step_status" valueReference="3" causality="parameter" variability="tunable"><Real start="0"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
)");
    const fs::path library = dir_ / "binaries/linux64/fake_fmu.so";
    fs::create_directories(library.parent_path());
    fs::copy_file(LSPI_TEST_FAKE_FMU, library);
    // Loaded here as well, so that the counts survive the host's dlclose: the host's dlopen of
    // the same file gets this very copy of the library. A folder per test, so a library per test.
    handle_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle_ == nullptr) throw std::runtime_error(std::string("dlopen: ") + dlerror());
    void* address = dlsym(handle_, "lspi_fake_fmu_calls");
    if (address == nullptr) throw std::runtime_error("the fake FMU exports no lspi_fake_fmu_calls");
    std::memcpy(&calls_, &address, sizeof address);
  }
  ~FakeFmu() {
    dlclose(handle_);
    fs::remove_all(dir_);
  }
  FakeFmu(const FakeFmu&) = delete;
  FakeFmu& operator=(const FakeFmu&) = delete;

  std::unique_ptr<FmuSimulator> simulator() const {
    return std::make_unique<FmuSimulator>(dir_.string(), "u", std::vector<std::string>{"x"},
                                          std::vector<std::string>{"x0"});
  }
  // How often the host called the FMI function `name`; "after fatal": FMI calls after fmi2Fatal.
  int calls(const char* name) const { return calls_(name); }

 private:
  fs::path dir_;
  void* handle_ = nullptr;
  int (*calls_)(const char*) = nullptr;
};

Vector vec1(double a) { return Vector::Constant(1, a); }

}  // namespace

TEST(FmuHostCalls, DestroyingAHealthySimulatorTerminatesAndFreesTheInstanceOnce) {
  FakeFmu fake("healthy");
  auto sim = fake.simulator();
  sim->set_state(vec1(1.0));
  Vector next(1);
  sim->step(2.0, next);
  EXPECT_EQ(next[0], 2.0);  // x' = u over the step size 0.5 of the model description
  EXPECT_EQ(fake.calls("fmi2Instantiate"), 1);
  EXPECT_EQ(fake.calls("fmi2DoStep"), 1);
  EXPECT_EQ(fake.calls("fmi2FreeInstance"), 0);
  sim.reset();
  EXPECT_EQ(fake.calls("fmi2Terminate"), 1);
  EXPECT_EQ(fake.calls("fmi2FreeInstance"), 1);
}

TEST(FmuHostCalls, AfterFmi2ErrorTheInstanceIsFreedButNotTerminated) {
  FakeFmu fake("error");
  auto sim = fake.simulator();
  sim->set_parameter("step_status", 3.0);  // fmi2Error
  sim->set_state(vec1(0.0));
  Vector next(1);
  const std::string m = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(m.find("fmi2DoStep returned fmi2Error at t = 0 s"), std::string::npos) << m;
  EXPECT_NE(m.find("The FMU logged: fmi2DoStep: failing on purpose with status 3"), std::string::npos) << m;
  sim.reset();
  EXPECT_EQ(fake.calls("fmi2DoStep"), 1);
  EXPECT_EQ(fake.calls("fmi2Terminate"), 0);  // not allowed in the error state
  EXPECT_EQ(fake.calls("fmi2FreeInstance"), 1);
}

TEST(FmuHostCalls, AfterFmi2FatalTheHostCallsNoFmiFunctionNotEvenFreeInstance) {
  FakeFmu fake("fatal");
  auto sim = fake.simulator();
  sim->set_parameter("step_status", 4.0);  // fmi2Fatal
  sim->set_state(vec1(0.0));
  Vector next(1);
  std::string m = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(m.find("fmi2DoStep returned fmi2Fatal at t = 0 s"), std::string::npos) << m;
  EXPECT_NE(m.find("create a new FmuSimulator"), std::string::npos) << m;
  // Every later use is refused by the host itself, before any FMI call.
  m = message_of([&] { sim->set_state(vec1(0.0)); });
  EXPECT_NE(m.find("an earlier FMI call returned fmi2Fatal"), std::string::npos) << m;
  EXPECT_THROW(sim->set_parameter("step_status", 0.0), FmuError);
  EXPECT_THROW(sim->step(1.0, next), FmuError);
  sim.reset();
  EXPECT_EQ(fake.calls("fmi2DoStep"), 1);  // the fatal step did happen
  EXPECT_EQ(fake.calls("after fatal"), 0);
  EXPECT_EQ(fake.calls("fmi2Terminate"), 0);
  EXPECT_EQ(fake.calls("fmi2FreeInstance"), 0);
}
#endif  // LSPI_TEST_FAKE_FMU

// --- the learning loop on the FMU ------------------------------------------------------------

TEST(FmuHost, AolspiLearnsThroughTaskEnvironment) {
  REQUIRE_FMU(dir, "dc_motor_pendulum");
  auto sim = pendulum(dir);
  const PendulumSwingup task;
  TaskEnvironment env(task, *sim);
  // The baseline: the score (37) of u = 0, summed here step by step without the agent code:
  // -2308.0 in docs/results.md. Every reward is <= 0, so only a comparison can show learning.
  const Matrix s0 = task.score_states();
  double zero_policy = 0.0;
  Vector x(2), next(2);
  for (Index i = 0; i < s0.rows(); ++i) {
    env.reset_to(s0.row(i).transpose(), x);
    for (int k = 0; k < 50; ++k) zero_policy += env.step(0.0, next).reward;
  }
  zero_policy /= static_cast<double>(s0.rows());
  EXPECT_NEAR(zero_policy, -2308.0, 0.1);

  // Table 5's AOLSPI with the presets' solver, for 100 trials (about 0.6 s): docs/results.md has
  // -2139 after 50 trials and -2017 after 300 (90-run means). Seeds 1 to 10 gave -1902 to -2191
  // here, 117 to 406 above u = 0; seed 1 gave -1962.
  LearningParameters p;
  p.seed = 1;
  p.solver = Solver::ShermanMorrison;
  Aolspi agent(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p,
               DictionaryParameters{"coherence", 0.5, 1.0});
  const auto records = learn(agent, env, 100, 150, ExplorationSchedule(0.95, 0.05, 150));
  ASSERT_EQ(records.size(), 100u);
  for (const TrialRecord& r : records) {
    EXPECT_EQ(r.steps, 150);
    EXPECT_FALSE(r.terminated);
    EXPECT_TRUE(std::isfinite(r.total_reward));
  }
  EXPECT_GT(agent.dictionary().size(), 10);
  EXPECT_TRUE(agent.td().theta().allFinite());
  EXPECT_NEAR(sim->time(), 150 * 0.005, 1e-9);  // the last trial ran its 150 steps
  const double s = score(agent, env, task);
  EXPECT_GT(s, zero_policy + 100.0) << "learnt " << s << ", u = 0 " << zero_policy;
}

// ---------------------------------------------------------------------------------------------
// Several inputs: FmuVectorSimulator on the two-link arm (plants/two_link_arm), against the rigid
// two-link equations written here in matrix form, and the arm's task on it.

namespace {

std::unique_ptr<FmuVectorSimulator> arm(const std::string& dir) {
  return std::make_unique<FmuVectorSimulator>(
      dir, std::vector<std::string>{"tau1", "tau2"},
      std::vector<std::string>{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"},
      std::vector<std::string>{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"});
}

// M(a) a'' + C(a, a') a' = tau (docs/two_link_arm.md) with the FMU's default constants, solved with
// Eigen's LU; x = (a1, a1', a2, a2').
Eigen::Vector4d arm_derivative(const Eigen::Vector4d& x, const Eigen::Vector2d& tau) {
  const double l1 = 0.4, m1 = 1.25, m2 = 0.8, I1 = 0.066, I2 = 0.043, c1 = 0.2, c2 = 0.2, b1 = 0.08, b2 = 0.02;
  const double p1 = m1 * c1 * c1 + m2 * l1 * l1 + I1, p2 = m2 * c2 * c2 + I2, p3 = m2 * l1 * c2;
  const double ca = std::cos(x[2]), sa = std::sin(x[2]);
  Eigen::Matrix2d M, C;
  M << p1 + p2 + 2.0 * p3 * ca, p2 + p3 * ca, p2 + p3 * ca, p2;
  C << b1 - p3 * x[3] * sa, -p3 * (x[1] + x[3]) * sa, p3 * x[1] * sa, b2;
  const Eigen::Vector2d w(x[1], x[3]);
  const Eigen::Vector2d acc = M.partialPivLu().solve(tau - C * w);
  return Eigen::Vector4d(x[1], acc[0], x[3], acc[1]);
}

// One sampling period (0.05 s) in 10 RK4 sub-steps, torques saturated, then wrap and clip.
Eigen::Vector4d arm_rk4(Eigen::Vector4d x, Eigen::Vector2d tau) {
  tau[0] = std::clamp(tau[0], -1.5, 1.5);
  tau[1] = std::clamp(tau[1], -1.0, 1.0);
  const double h = 0.005;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector4d k1 = arm_derivative(x, tau);
    const Eigen::Vector4d k2 = arm_derivative(x + 0.5 * h * k1, tau);
    const Eigen::Vector4d k3 = arm_derivative(x + 0.5 * h * k2, tau);
    const Eigen::Vector4d k4 = arm_derivative(x + h * k3, tau);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  for (int i : {0, 2}) {
    x[i] = std::fmod(x[i] + kPi, 2.0 * kPi);
    if (x[i] < 0.0) x[i] += 2.0 * kPi;
    x[i] -= kPi;
  }
  for (int i : {1, 3}) x[i] = std::clamp(x[i], -2.0 * kPi, 2.0 * kPi);
  return x;
}

}  // namespace

TEST(FmuVectorHost, OneArmStepMatchesRk4OfTheTwoLinkEquations) {
  REQUIRE_FMU(dir, "two_link_arm");
  auto sim = arm(dir);
  EXPECT_EQ(sim->state_dim(), 4);
  EXPECT_EQ(sim->action_dim(), 2);
  EXPECT_DOUBLE_EQ(sim->step_size(), 0.05);
  Vector next(4);
  const Eigen::Vector4d starts[] = {{0.0, 0.0, 0.0, 0.0}, {1.0, -2.0, -0.5, 3.0}, {-3.0, 6.0, 2.5, -6.0},
                                    {0.3, 0.1, 3.1, 0.0}};
  const Eigen::Vector2d torques[] = {{0.0, 0.0}, {1.5, -1.0}, {-0.7, 0.4}, {5.0, -9.0}};
  for (const Eigen::Vector4d& x : starts)
    for (const Eigen::Vector2d& tau : torques) {
      sim->set_state(x);
      sim->step(tau, next);
      const Eigen::Vector4d expected = arm_rk4(x, tau);
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(next[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])))
            << "x " << x.transpose() << " tau " << tau.transpose() << " i " << i;
    }
  // Saturation: torques beyond the bounds act as the bounds.
  Vector at_bound(4), beyond(4);
  sim->set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  sim->step(Eigen::Vector2d(1.5, -1.0), at_bound);
  sim->set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  sim->step(Eigen::Vector2d(7.0, -4.0), beyond);
  EXPECT_EQ(at_bound, beyond);
  // Rest with no torque is an equilibrium in the horizontal plane, exactly.
  sim->set_state(Eigen::Vector4d(1.0, 0.0, -2.0, 0.0));
  for (int i = 0; i < 50; ++i) sim->step(Eigen::Vector2d(0.0, 0.0), next);
  EXPECT_EQ(next, Vector(Eigen::Vector4d(1.0, 0.0, -2.0, 0.0)));
  EXPECT_NEAR(sim->time(), 2.5, 1e-12);
}

TEST(FmuVectorHost, StepAllocatesNothingAndBadActionsAreRefusedBeforeTheFmu) {
  REQUIRE_FMU(dir, "two_link_arm");
  auto sim = arm(dir);
  sim->set_state(Eigen::Vector4d(1.0, 0.0, 0.5, 0.0));
  Vector next(4);
  const Vector tau = Eigen::Vector2d(0.3, -0.2);
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 500; ++i) sim->step(tau, next);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
  const double t = sim->time();
  EXPECT_THROW(sim->step(Vector::Zero(3), next), InvalidArgument);
  EXPECT_THROW(sim->step(Eigen::Vector2d(0.0, std::nan("")), next), InvalidArgument);
  EXPECT_THROW(sim->step(Eigen::Vector2d(INFINITY, 0.0), next), InvalidArgument);
  EXPECT_EQ(sim->time(), t);  // nothing reached the FMU
  EXPECT_NE(message_of([&] { sim->step(Vector::Zero(1), next); }).find("action"), std::string::npos);
  sim->step(tau, next);  // still usable
}

TEST(FmuVectorHost, NamesThatAreNotRealInputsAreRefusedWithTheInputsListed) {
  REQUIRE_FMU(dir, "two_link_arm");
  const std::vector<std::string> outs{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"};
  const std::vector<std::string> starts{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"};
  const auto make = [&](std::vector<std::string> inputs) { FmuVectorSimulator s(dir, std::move(inputs), outs, starts); };
  const std::string wrong = message_of([&] { make({"tau1", "alpha1"}); });
  EXPECT_NE(wrong.find("inputs"), std::string::npos) << wrong;
  EXPECT_NE(wrong.find("tau2"), std::string::npos) << wrong;  // the list of the FMU's Real inputs
  EXPECT_THROW(make({"tau1", "tau1"}), InvalidArgument);
  EXPECT_THROW(make({}), InvalidArgument);
  EXPECT_THROW(make({"torque"}), InvalidArgument);
  // One input of two is allowed (the other keeps its start value 0).
  FmuVectorSimulator one(dir, {"tau2"}, outs, starts);
  EXPECT_EQ(one.action_dim(), 1);
}

TEST(TwoLinkArmTask, RewardBoxAndScoreStates) {
  const TwoLinkArmTask task;
  EXPECT_EQ(task.action_low(), Vector(Eigen::Vector2d(-1.5, -1.0)));
  EXPECT_EQ(task.action_high(), Vector(Eigen::Vector2d(1.5, 1.0)));
  const Eigen::Vector4d x(0.5, -2.0, 1.5, 3.0);
  // -x^T diag(1, 0.05, 1, 0.05) x of the current state; the next state and the torque do not count.
  const double expected = -(0.25 + 0.05 * 4.0 + 2.25 + 0.05 * 9.0);
  const StepOutcome o = task.outcome(x, Eigen::Vector2d(1.0, 1.0), Eigen::Vector4d::Zero());
  EXPECT_DOUBLE_EQ(o.reward, expected);
  EXPECT_FALSE(o.terminal);
  const Matrix s = task.score_states();
  ASSERT_EQ(s.rows(), 15);
  ASSERT_EQ(s.cols(), 4);
  EXPECT_TRUE(s.col(1).isZero() && s.col(3).isZero());
  for (Index i = 0; i < s.rows(); ++i) EXPECT_FALSE(s(i, 0) == 0.0 && s(i, 2) == 0.0);
  Rng rng(3);
  Vector start(4);
  const Vector lo = task.state_low(), hi = task.state_high();
  for (int i = 0; i < 200; ++i) {
    task.sample_initial_state(rng, start);
    EXPECT_TRUE((start.array() >= lo.array()).all() && (start.array() <= hi.array()).all());
  }
  EXPECT_THROW(TwoLinkArmTask(1.5), InvalidArgument);
}

TEST(TwoLinkArmTask, TaskEnvironmentOnTheNativeArm) {
  REQUIRE_FMU(dir, "two_link_arm");
  auto sim = arm(dir);
  const TwoLinkArmTask task;
  VectorTaskEnvironment env(task, *sim);
  Vector s(4), next(4);
  env.reset_to(Eigen::Vector4d(0.5, 0.0, -0.5, 0.0), s);
  const StepOutcome o = env.step(Eigen::Vector2d(-1.0, 0.5), next);
  EXPECT_DOUBLE_EQ(o.reward, two_link_arm_reward(s));
  const Eigen::Vector4d expected = arm_rk4(Eigen::Vector4d(0.5, 0.0, -0.5, 0.0), Eigen::Vector2d(-1.0, 0.5));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(next[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])));
  EXPECT_THROW(env.step(Eigen::Vector2d(2.0, 0.0), next), InvalidArgument);  // outside the task's box
}

// --- a Real input's declared min and max, checked at step time by every native host ----------
//
// The same binary with and without min="-2" max="2.5" on its input u: inside the range (bounds
// included) the bounded FMU steps exactly as the plain one; outside, the step is refused with
// InvalidArgument naming the FMU, the input, the value and the range, before any FMI call (time
// and state unchanged, the next good step again the plain one's), where the plain FMU, which
// declares no range, takes the value (its saturation is inside the model, as in the paper).

namespace {

void expect_input_range_checked(Simulator& bounded, Simulator& plain, const std::string& model) {
  Vector a(2), b(2);
  bounded.set_state(vec2(0.3, -1.0));
  plain.set_state(vec2(0.3, -1.0));
  for (const double u : {2.5, -2.0, 0.7}) {
    bounded.step(u, a);
    plain.step(u, b);
    EXPECT_EQ(a, b) << model << " u " << u;
  }
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 100; ++i) bounded.step(i % 2 ? 2.5 : -2.0, a);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0) << model;
  for (int i = 0; i < 100; ++i) plain.step(i % 2 ? 2.5 : -2.0, b);
  const Vector kept = a;
  for (const double u : {2.6, -2.0000001, 1e300}) {
    const std::string m = message_of([&] { bounded.step(u, a); });
    EXPECT_NE(m.find("invalid action"), std::string::npos) << m;
    EXPECT_NE(m.find("input 'u'"), std::string::npos) << m;
    EXPECT_NE(m.find(model), std::string::npos) << m;
    EXPECT_NE(m.find("[-2, 2.5]"), std::string::npos) << m;
    EXPECT_THROW(bounded.step(u, a), InvalidArgument);
    EXPECT_EQ(a, kept) << model;  // next_state untouched
  }
  bounded.step(1.0, a);
  plain.step(1.0, b);
  EXPECT_EQ(a, b) << model;  // the refusals changed nothing: same time, same state
}

}  // namespace

TEST(FmuInputBounds, EveryNativeHostRefusesAnInputOutsideItsDeclaredRangeBeforeTheFmu) {
  REQUIRE_FMU(cs, "dc_motor_pendulum");
  REQUIRE_FMU(me, "pendulum_me");
  REQUIRE_FMU(v3, "pendulum_fmi3");
  const std::vector<std::string> outs{"alpha", "alpha_dot"}, starts{"alpha0", "alpha_dot0"};
  const std::string range = "min=\"-2\" max=\"2.5\"";
  {
    FmuSimulator bounded(lspi_test::with_attributes(cs, "bounds_cs", "u", range), "u", outs, starts);
    FmuSimulator plain(cs, "u", outs, starts);
    expect_input_range_checked(bounded, plain, "FMU '" + bounded.model_name() + "'");
    EXPECT_EQ(bounded.time(), plain.time());
    Vector next(2);
    plain.step(2.6, next);  // no declared range: any finite value, as before
  }
  {
    FmuModelExchangeSimulator bounded(lspi_test::with_attributes(me, "bounds_me", "u", range), "u", outs, {});
    FmuModelExchangeSimulator plain(me, "u", outs, {});
    expect_input_range_checked(bounded, plain, "FMU '" + bounded.model_name() + "'");
    EXPECT_EQ(bounded.time(), plain.time());
  }
  {
    Fmi3Simulator bounded(lspi_test::with_attributes(v3, "bounds_fmi3", "u", range), "u", outs, starts);
    Fmi3Simulator plain(v3, "u", outs, starts);
    expect_input_range_checked(bounded, plain, "FMU '" + bounded.model_name() + "'");
    EXPECT_EQ(bounded.time(), plain.time());
  }
  // A range that takes no value is the FMU's fault: FmuError at construction, naming the input.
  const std::string m = message_of([&] {
    FmuSimulator s(lspi_test::with_attributes(cs, "bounds_empty", "u", "min=\"1\" max=\"-1\""), "u", outs, starts);
  });
  EXPECT_NE(m.find("'u' takes no value"), std::string::npos) << m;
  for (const char* tag : {"bounds_cs", "bounds_me", "bounds_fmi3", "bounds_empty"}) fs::remove_all(scratch(tag));
}

TEST(FmuInputBounds, TheVectorHostChecksEachInputAgainstItsOwnRange) {
  REQUIRE_FMU(dir, "two_link_arm");
  const std::string copy = lspi_test::with_attributes(dir, "bounds_arm", "tau1", "min=\"-1\" max=\"1\"");
  const std::vector<std::string> outs{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"};
  const std::vector<std::string> starts{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"};
  FmuVectorSimulator bounded(copy, {"tau1", "tau2"}, outs, starts);
  FmuVectorSimulator plain(dir, {"tau1", "tau2"}, outs, starts);
  Vector a(4), b(4);
  bounded.set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  plain.set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  bounded.step(Eigen::Vector2d(1.0, 5.0), a);  // tau2 declares no range: 5 is taken (saturated inside)
  plain.step(Eigen::Vector2d(1.0, 5.0), b);
  EXPECT_EQ(a, b);
  const double t = bounded.time();
  const std::string m = message_of([&] { bounded.step(Eigen::Vector2d(-1.25, 0.0), a); });
  EXPECT_NE(m.find("input 'tau1'"), std::string::npos) << m;
  EXPECT_NE(m.find("[-1, 1]"), std::string::npos) << m;
  EXPECT_NE(m.find("-1.25"), std::string::npos) << m;
  EXPECT_THROW(bounded.step(Eigen::Vector2d(1.5, 0.0), a), InvalidArgument);
  EXPECT_EQ(bounded.time(), t);
  bounded.step(Eigen::Vector2d(-1.0, 0.5), a);
  plain.step(Eigen::Vector2d(-1.0, 0.5), b);
  EXPECT_EQ(a, b);
  fs::remove_all(copy);
}

// --- several Real inputs on the native Model Exchange host ------------------------------------
//
// tests/fmus/arm_me is the shipped arm's table and equations (plants/two_link_arm/arm_model.h) as
// an ME FMU whose wrap and clip happen at a time event every 0.05 s: with the CS wrapper's 10 RK4
// sub-steps the ME vector host gives the co-simulation arm's trajectories bit for bit.
TEST(FmuModelExchangeVectorHost, TheArmAsModelExchangeGivesTheCoSimulationArmsTrajectoriesBitForBit) {
  REQUIRE_FMU(cs_dir, "two_link_arm");
  REQUIRE_FMU(me_dir, "arm_me");
  const std::vector<std::string> outs{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"};
  const std::vector<std::string> starts{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"};
  MeSolverOptions rk4;
  rk4.substeps = 10;
  FmuModelExchangeVectorSimulator me(me_dir, {"tau1", "tau2"}, outs, starts, 0.0, rk4);
  auto cs = arm(cs_dir);
  EXPECT_EQ(me.action_dim(), 2);
  EXPECT_EQ(me.state_dim(), 4);
  EXPECT_EQ(me.step_size(), 0.05);
  Vector a(4), b(4);
  for (const Eigen::Vector4d& x : {Eigen::Vector4d(0.0, 0.0, 0.0, 0.0), Eigen::Vector4d(1.0, -2.0, -0.5, 3.0),
                                   Eigen::Vector4d(-3.0, 6.0, 2.5, -6.0)}) {
    me.set_state(x);
    cs->set_state(x);
    for (int i = 0; i < 120; ++i) {
      const Eigen::Vector2d tau(2.0 * std::sin(i / 7.0), -1.3 * std::cos(i / 5.0));  // saturating at times
      me.step(tau, a);
      cs->step(tau, b);
      ASSERT_EQ(a, b) << "step " << i << " from " << x.transpose();
    }
    EXPECT_EQ(me.events(), 120u);  // the wrap-and-clip time event at every step's end
    EXPECT_EQ(me.time(), cs->time());
  }
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 100; ++i) me.step(Eigen::Vector2d(0.3, -0.2), a);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
  // Bad actions are refused before the FMU, naming "action"; a bad name lists the Real inputs.
  const double t = me.time();
  EXPECT_THROW(me.step(Vector::Zero(3), a), InvalidArgument);
  EXPECT_THROW(me.step(Eigen::Vector2d(0.0, std::nan("")), a), InvalidArgument);
  EXPECT_EQ(me.time(), t);
  const std::string m = message_of([&] { FmuModelExchangeVectorSimulator s(me_dir, {"tau1", "alpha1"}, outs, starts); });
  EXPECT_NE(m.find("inputs"), std::string::npos) << m;
  EXPECT_NE(m.find("tau2"), std::string::npos) << m;
  EXPECT_THROW(FmuModelExchangeVectorSimulator(me_dir, {}, outs, starts), InvalidArgument);
  EXPECT_THROW(FmuModelExchangeVectorSimulator(cs_dir, {"tau1", "tau2"}, outs, starts), FmuError);  // CS only
  // A declared range on one input is checked there as on the other hosts.
  const std::string bounded = lspi_test::with_attributes(me_dir, "bounds_arm_me", "tau2", "min=\"-0.5\" max=\"0.5\"");
  FmuModelExchangeVectorSimulator limited(bounded, {"tau1", "tau2"}, outs, starts, 0.0, rk4);
  limited.set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  limited.step(Eigen::Vector2d(3.0, 0.5), a);
  const std::string r = message_of([&] { limited.step(Eigen::Vector2d(0.0, -0.75), a); });
  EXPECT_NE(r.find("input 'tau2'"), std::string::npos) << r;
  EXPECT_NE(r.find("[-0.5, 0.5]"), std::string::npos) << r;
  fs::remove_all(bounded);
  // A parameter reaches both alike (tunable: in event mode on ME).
  me.set_parameter("b1", 0.3);
  cs->set_parameter("b1", 0.3);
  me.set_state(Eigen::Vector4d(0.5, 1.0, 0.0, -1.0));
  cs->set_state(Eigen::Vector4d(0.5, 1.0, 0.0, -1.0));
  for (int i = 0; i < 20; ++i) {
    me.step(Eigen::Vector2d(0.5, 0.5), a);
    cs->step(Eigen::Vector2d(0.5, 0.5), b);
    ASSERT_EQ(a, b) << "step " << i << " with b1 = 0.3";
  }
#ifdef LSPI_WITH_CVODE
  MeSolverOptions cvode;
  cvode.solver = MeSolver::cvode;
  cvode.rtol = 1e-10;
  cvode.atol = 1e-12;
  FmuModelExchangeVectorSimulator stiff(me_dir, {"tau1", "tau2"}, outs, starts, 0.0, cvode);
  stiff.set_state(Eigen::Vector4d(1.0, -2.0, -0.5, 3.0));
  cs->set_parameter("b1", 0.08);
  cs->set_state(Eigen::Vector4d(1.0, -2.0, -0.5, 3.0));
  for (int i = 0; i < 10; ++i) {
    stiff.step(Eigen::Vector2d(1.0, -0.5), a);
    cs->step(Eigen::Vector2d(1.0, -0.5), b);
  }
  EXPECT_LT((a - b).norm(), 1e-6) << a.transpose() << " vs " << b.transpose();
#endif
}
