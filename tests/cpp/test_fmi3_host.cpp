// The native FMI 3.0 host (fmi3_host.hpp) and its model-description reader, against the FMI 3.0
// pendulum tests/fmus/pendulum_fmi3 (the shipped pendulum's table and equations, built with
// plants/common/fmi3_cosim.c) and the FMI 2.0 pendulum, both extracted into the build tree by
// plants/CMakeLists.txt. Both wrappers integrate with plant_integrate.h, so the two FMUs must give
// the same numbers bit for bit.
#include "lspi/agents.hpp"
#include "lspi/fmi3_host.hpp"
#include "lspi/fmi3_vector_host.hpp"
#include "lspi/fmi_host.hpp"
#include "lspi/fmi_vector_host.hpp"
#include "lspi/learning.hpp"
#include "lspi/model_description.hpp"
#include "lspi/task.hpp"

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <cstring>
#include <stdexcept>

#include <dlfcn.h>
#include <unistd.h>

using namespace lspi;
namespace fs = std::filesystem;

namespace {

using lspi_test::kPi;
using lspi_test::message_of;
using lspi_test::scratch;
using lspi_test::vec2;
using lspi_test::write;

std::string fmu_dir(const char* name) { return lspi_test::required_fmu_dir(name); }

std::unique_ptr<Fmi3Simulator> pendulum3(double step_size = 0.0) {
  return std::make_unique<Fmi3Simulator>(fmu_dir("pendulum_fmi3"), "u", std::vector<std::string>{"alpha", "alpha_dot"},
                                         std::vector<std::string>{"alpha0", "alpha_dot0"}, step_size);
}

std::unique_ptr<FmuSimulator> pendulum2(double step_size = 0.0) {
  return std::make_unique<FmuSimulator>(fmu_dir("dc_motor_pendulum"), "u",
                                        std::vector<std::string>{"alpha", "alpha_dot"},
                                        std::vector<std::string>{"alpha0", "alpha_dot0"}, step_size);
}

// 400 steps from x0 under a swinging input (saturating at both ends), one column per step.
Matrix trajectory(Simulator& sim, const Vector& x0) {
  Matrix out(2, 400);
  sim.set_state(x0);
  Vector next(2);
  for (Index i = 0; i < out.cols(); ++i) {
    sim.step(4.0 * std::sin(0.03 * static_cast<double>(i)), next);
    out.col(i) = next;
  }
  return out;
}

// An FMI 3.0 model description with `variables` inside <ModelVariables>.
std::string fmi3_xml(const std::string& variables, const std::string& interfaces = R"(<CoSimulation modelIdentifier="m"/>)") {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{t}">
  )" + interfaces + R"(
  <ModelVariables>
)" + variables + R"(
  </ModelVariables>
</fmiModelDescription>
)";
}

}  // namespace

// --- model description reader -------------------------------------------------------------

TEST(ModelDescriptionFmi3, AVariableTakesTheBoundsOfItsDeclaredTypeWhereItHasNone) {
  const std::string types = R"(<CoSimulation modelIdentifier="m"/>
  <TypeDefinitions><Int8Type name="Gear" min="-2" max="5"/><Float64Type name="Torque" max="1.5"/></TypeDefinitions>)";
  const ModelDescription md = parse_model_description_fmi3(fmi3_xml(R"(
    <Int8 name="g" valueReference="1" causality="input" declaredType="Gear" start="0"/>
    <Int8 name="h" valueReference="2" causality="input" declaredType="Gear" min="0"/>
    <Float64 name="t" valueReference="3" causality="input" declaredType="Torque" start="0"/>)", types), "t.xml");
  EXPECT_EQ(md.find("g")->min.value_or("none"), "-2");
  EXPECT_EQ(md.find("g")->max.value_or("none"), "5");
  EXPECT_EQ(md.find("h")->min.value_or("none"), "0");  // its own wins
  EXPECT_EQ(md.find("h")->max.value_or("none"), "5");
  EXPECT_EQ(md.find("t")->max.value_or("none"), "1.5");
  const std::string unknown = message_of([&] {
    parse_model_description_fmi3(fmi3_xml(R"(<Int8 name="u" valueReference="4" declaredType="Nope"/>)", types), "t.xml");
  });
  EXPECT_NE(unknown.find("'u' has declaredType 'Nope', which no type"), std::string::npos) << unknown;
  const std::string mismatch = message_of([&] {
    parse_model_description_fmi3(fmi3_xml(R"(<Int16 name="w" valueReference="4" declaredType="Gear"/>)", types), "t.xml");
  });
  EXPECT_NE(mismatch.find("'w' (Int16) has declaredType 'Gear', which is a <Int8Type>, not a <Int16Type>"), std::string::npos) << mismatch;
}

TEST(ModelDescriptionFmi3, ReadsVariablesTheirTypesAndTheFmi3Defaults) {
  const ModelDescription md = parse_model_description_fmi3(fmi3_xml(R"(
    <Float64 name="x" valueReference="4" causality="parameter" variability="fixed" start=" -1.5 "/>
    <Int32 name="n" valueReference="5" causality="parameter" variability="fixed" start="2"/>
    <UInt64 name="big" valueReference="6"/>
    <Float64 name="y" valueReference="7" causality="output"><Alias name="z"/></Float64>
  )", R"(<ModelExchange modelIdentifier="m"/><CoSimulation modelIdentifier="m_cs"/>
  <DefaultExperiment stepSize="0.01"/>)"), "t.xml");
  EXPECT_EQ(md.fmi_version, "3.0");
  EXPECT_EQ(md.guid, "{t}");  // the instantiationToken
  EXPECT_TRUE(md.has_co_simulation);
  EXPECT_TRUE(md.has_model_exchange);
  EXPECT_FALSE(md.has_scheduled_execution);
  EXPECT_EQ(md.model_identifier, "m_cs");
  ASSERT_TRUE(md.default_step_size.has_value());
  EXPECT_EQ(*md.default_step_size, 0.01);
  ASSERT_EQ(md.variables.size(), 4u);
  EXPECT_EQ(md.variables[0].type, VariableType::Real);
  EXPECT_EQ(md.variables[0].type_name, "Float64");
  EXPECT_EQ(md.variables[0].value_reference, 4u);
  EXPECT_EQ(md.variables[0].start.value_or(""), " -1.5 ");
  EXPECT_EQ(md.variables[1].type, VariableType::Integer);
  EXPECT_EQ(md.variables[1].type_name, "Int32");
  EXPECT_EQ(md.variables[2].type, VariableType::Other);
  EXPECT_EQ(md.variables[2].type_name, "UInt64");
  EXPECT_EQ(md.variables[2].causality, "local");        // FMI 3.0 default
  EXPECT_EQ(md.variables[2].variability, "discrete");   // FMI 3.0 default for a non-float
  EXPECT_EQ(md.variables[3].variability, "continuous");  // ... and for a float
}

TEST(ModelDescriptionFmi3, RefusesClocksArraysAndOtherVersionsNamingTheVariable) {
  const std::string clock = message_of([] {
    parse_model_description_fmi3(fmi3_xml(R"(<Clock name="tick" valueReference="1" causality="input"/>)"), "c.xml");
  });
  EXPECT_NE(clock.find("c.xml:"), std::string::npos) << clock;
  EXPECT_NE(clock.find("'tick' is a Clock"), std::string::npos) << clock;
  const std::string clocked = message_of([] {
    parse_model_description_fmi3(fmi3_xml(R"(<Float64 name="y" valueReference="2" clocks="1"/>)"), "c.xml");
  });
  EXPECT_NE(clocked.find("'y' is clocked"), std::string::npos) << clocked;
  const std::string array = message_of([] {
    parse_model_description_fmi3(
        fmi3_xml(R"(<Float64 name="v" valueReference="3" start="1 2 3"><Dimension start="3"/></Float64>)"), "a.xml");
  });
  EXPECT_NE(array.find("'v' is an array"), std::string::npos) << array;
  for (const char* version : {"2.0", "1.0"}) {
    const std::string text = std::string(R"(<fmiModelDescription fmiVersion=")") + version +
                             R"(" modelName="m" guid="{g}"><CoSimulation modelIdentifier="m"/></fmiModelDescription>)";
    const std::string old = message_of([&] { parse_model_description_fmi3(text, "o.xml"); });
    EXPECT_NE(old.find(std::string("fmiVersion is '") + version + "', expected FMI 3.0"), std::string::npos) << old;
  }
}

TEST(ModelDescriptionFmi3, ReadsThePendulumFmu) {
  const ModelDescription md = read_model_description_fmi3(fmu_dir("pendulum_fmi3") + "/modelDescription.xml");
  EXPECT_EQ(md.model_name, "pendulum_fmi3");
  EXPECT_EQ(md.model_identifier, "pendulum_fmi3");
  EXPECT_EQ(md.variables.size(), 16u);  // the FMI 2.0 pendulum's 15 and time
  const ScalarVariable* alpha0 = md.find("alpha0");
  ASSERT_NE(alpha0, nullptr);
  EXPECT_EQ(alpha0->value_reference, 9u);
  EXPECT_EQ(alpha0->variability, "fixed");
  ASSERT_NE(md.find("time"), nullptr);
  EXPECT_EQ(md.find("time")->causality, "independent");
}

// --- the host against the FMI 3.0 pendulum ---------------------------------------------------

TEST(Fmi3Host, TrajectoriesEqualTheFmi2PendulumsBitForBit) {
  auto fmi3 = pendulum3();
  auto fmi2 = pendulum2();
  EXPECT_EQ(fmi3->step_size(), 0.005);
  for (const Vector& x0 : {vec2(-kPi, 0.0), vec2(0.3, -2.0), vec2(3.0, 40.0)}) {
    const Matrix a = trajectory(*fmi3, x0), b = trajectory(*fmi2, x0);
    EXPECT_EQ(a, b) << "from " << x0.transpose();
    EXPECT_NE(a.col(0), a.col(399));  // it moves
  }
  EXPECT_NEAR(fmi3->time(), 400 * 0.005, 1e-12);
  // A tunable parameter reaches both FMUs alike (for the Int32 n_substeps see Fmi3HostDiscreteInputs).
  fmi3->set_parameter("R", 12.0);
  fmi2->set_parameter("R", 12.0);
  EXPECT_EQ(trajectory(*fmi3, vec2(1.0, 0.0)), trajectory(*fmi2, vec2(1.0, 0.0)));
}

TEST(Fmi3Host, ResetGivesTheSameTrajectoryAndASecondInstanceAgrees) {
  auto sim = pendulum3();
  const Matrix first = trajectory(*sim, vec2(-kPi + 0.2, 1.0));
  EXPECT_EQ(trajectory(*sim, vec2(-kPi + 0.2, 1.0)), first);
  auto other = pendulum3();
  EXPECT_EQ(trajectory(*other, vec2(-kPi + 0.2, 1.0)), first);
}

TEST(Fmi3Host, StepAllocatesNothing) {
  auto sim = pendulum3();
  sim->set_state(vec2(1.0, 0.0));
  Vector next(2);
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 1000; ++i) sim->step(i % 2 ? 3.0 : -3.0, next);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
}

TEST(Fmi3Host, BadNamesAreInvalidArgumentsNamingTheVariableAndTheRule) {
  const std::string dir = fmu_dir("pendulum_fmi3");
  using Names = std::vector<std::string>;
  const auto make = [&](const std::string& input, Names outputs, Names starts) {
    return message_of([&] { Fmi3Simulator(dir, input, outputs, starts); });
  };
  const std::string input = make("v", {"alpha", "alpha_dot"}, {"alpha0", "alpha_dot0"});
  EXPECT_NE(input.find("there is no variable 'v'"), std::string::npos) << input;
  EXPECT_NE(input.find("(such inputs: u (Float64))"), std::string::npos) << input;
  const std::string output = make("u", {"alpha", "J"}, {"alpha0", "alpha_dot0"});
  EXPECT_NE(output.find("'J' has causality parameter"), std::string::npos) << output;
  const std::string int32 = make("u", {"alpha", "alpha_dot"}, {"alpha0", "n_substeps"});
  EXPECT_NE(int32.find("'n_substeps' is of type Int32"), std::string::npos) << int32;
  // alpha is an output with initial="calculated": FMI 3.0 does not let an importer set it.
  const std::string calculated = make("u", {"alpha", "alpha_dot"}, {"alpha", "alpha_dot"});
  EXPECT_NE(calculated.find("'alpha' has causality output and initial=\"calculated\""), std::string::npos)
      << calculated;
  const std::string from_input = make("u", {"alpha", "alpha_dot"}, {"u", "alpha_dot0"});
  EXPECT_NE(from_input.find("'u' is an input"), std::string::npos) << from_input;
  EXPECT_THROW(std::make_unique<Fmi3Simulator>(dir, "u", Names{"alpha"}, Names{"alpha0", "alpha_dot0"}), InvalidArgument);
  auto sim = pendulum3();
  EXPECT_THROW(sim->set_parameter("alpha", 1.0), InvalidArgument);
}

TEST(Fmi3Host, RejectedCallsAreFmuErrorsNamingCallAndTime) {
  auto sim = pendulum3();
  Vector next(2);
  EXPECT_THROW(sim->step(0.0, next), FmuError);  // not initialised
  sim->set_state(vec2(0.0, 0.0));
  sim->step(1.0, next);
  // R is tunable, so it reaches the FMU at once, which refuses R <= 0.
  const std::string refused = message_of([&] { sim->set_parameter("R", -1.0); });
  EXPECT_NE(refused.find("fmi3SetFloat64 returned fmi3Error"), std::string::npos) << refused;
  EXPECT_NE(refused.find("R = -1"), std::string::npos) << refused;
  EXPECT_NE(refused.find("The FMU logged: fmi3SetFloat64: value -1 for 'R' is outside its range (0"),
            std::string::npos)
      << refused;
  EXPECT_FALSE(sim->initialized());
  EXPECT_THROW(sim->step(1.0, next), FmuError);  // until a new episode
  sim->set_state(vec2(0.0, 0.0));                // which works again
  sim->step(1.0, next);
  EXPECT_TRUE(sim->initialized());
}

TEST(Fmi3Host, WrongFmusAreFmuErrorsNamingTheFmuAndTheRule) {
  using Names = std::vector<std::string>;
  // The FMI 2.0 pendulum given to the FMI 3.0 host.
  const std::string fmi2 = message_of([] {
    Fmi3Simulator(fmu_dir("dc_motor_pendulum"), "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
  });
  EXPECT_NE(fmi2.find("dc_motor_pendulum"), std::string::npos) << fmi2;
  EXPECT_NE(fmi2.find("Fmi3Simulator cannot run it"), std::string::npos) << fmi2;
  EXPECT_NE(fmi2.find("fmiVersion is '2.0', expected FMI 3.0"), std::string::npos) << fmi2;
  EXPECT_THROW(Fmi3Simulator(fmu_dir("dc_motor_pendulum"), "u", Names{"alpha"}, Names{"alpha0"}), FmuError);

  // ... and the other way round: the FMI 2.0 host says the FMU is FMI 3.0 and which host runs it.
  const std::string fmi3 = message_of([] {
    FmuSimulator(fmu_dir("pendulum_fmi3"), "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
  });
  EXPECT_NE(fmi3.find("fmiVersion is '3.0': an FMI 3.0 model description"), std::string::npos) << fmi3;
  EXPECT_NE(fmi3.find("Fmi3Simulator"), std::string::npos) << fmi3;

  // The FMI 3.0 pendulum's folder with a model description edited: an array, a clock, ME only.
  const fs::path source = fmu_dir("pendulum_fmi3");
  std::ifstream in(source / "modelDescription.xml");
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto edited = [&](const std::string& name, const std::string& from, const std::string& to) {
    const fs::path dir = scratch(name);
    fs::copy(source / "binaries", dir / "binaries", fs::copy_options::recursive);
    std::string text = original;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    write(dir / "modelDescription.xml", text);
    const std::string message = message_of([&] {
      Fmi3Simulator(dir.string(), "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
    });
    fs::remove_all(dir);
    return message;
  };
  const std::string array = edited("array", R"(description="Simulation time"/>)",
                                   R"(description="Simulation time"/>
    <Float64 name="gains" valueReference="16" causality="parameter" variability="tunable" start="1 2"><Dimension start="2"/></Float64>)");
  EXPECT_NE(array.find("'gains' is an array"), std::string::npos) << array;
  EXPECT_NE(array.find("arrays are not supported"), std::string::npos) << array;
  const std::string clock = edited("clock", R"(description="Simulation time"/>)",
                                   R"(description="Simulation time"/>
    <Clock name="tick" valueReference="16" causality="input" intervalVariability="triggered"/>)");
  EXPECT_NE(clock.find("'tick' is a Clock: FMI 3.0 clocks are not supported"), std::string::npos) << clock;
  const std::string me = edited("me", R"(<CoSimulation
    modelIdentifier="pendulum_fmi3")", R"(<ModelExchange
    modelIdentifier="pendulum_fmi3")");
  EXPECT_NE(me.find("no CoSimulation element (the FMU is Model Exchange only)"), std::string::npos) << me;
  const std::string se = edited("se", R"(<CoSimulation
    modelIdentifier="pendulum_fmi3")", R"(<ScheduledExecution
    modelIdentifier="pendulum_fmi3")");
  EXPECT_NE(se.find("(the FMU is Scheduled Execution only)"), std::string::npos) << se;
  // A token that is not the binary's: the FMU refuses to instantiate, and says why.
  const std::string token = edited("token", R"(instantiationToken="{5b0e)", R"(instantiationToken="{0000)");
  EXPECT_NE(token.find("fmi3InstantiateCoSimulation returned NULL"), std::string::npos) << token;
  EXPECT_NE(token.find("does not match the binary's"), std::string::npos) << token;
  // No binary for this platform.
  const fs::path empty = scratch("nobinary");
  fs::copy_file(source / "modelDescription.xml", empty / "modelDescription.xml");
  const std::string binary = message_of([&] {
    Fmi3Simulator(empty.string(), "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
  });
  fs::remove_all(empty);
  EXPECT_NE(binary.find("no binary"), std::string::npos) << binary;
  EXPECT_NE(binary.find("x86_64-linux"), std::string::npos) << binary;
}

TEST(Fmi3Host, AolspiLearnsTheSameAsOnTheFmi2Pendulum) {
  // The trajectories are bit-identical, so learning on either FMU must give the same agent.
  const PendulumSwingup task;
  const auto learn_on = [&](Simulator& sim) {
    TaskEnvironment env(task, sim);
    LearningParameters p;
    p.seed = 3;
    p.solver = Solver::ShermanMorrison;
    auto agent = std::make_unique<Aolspi>(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p,
                                          DictionaryParameters{"coherence", 0.5, 1.0});
    learn(*agent, env, 10, 150, ExplorationSchedule(0.95, 0.05, 150));
    return agent;
  };
  auto fmi3 = pendulum3();
  auto fmi2 = pendulum2();
  const auto a = learn_on(*fmi3);
  const auto b = learn_on(*fmi2);
  ASSERT_GT(a->dictionary().size(), 3);
  EXPECT_EQ(a->dictionary().size(), b->dictionary().size());
  EXPECT_EQ(Matrix(a->dictionary().points()), Matrix(b->dictionary().points()));
  EXPECT_EQ(a->td().theta(), b->td().theta());
}

// --- Int32 and Boolean inputs and parameters (tests/fmus/pendulum_fmi3_integer_input and
// pendulum_fmi3_switch: the FMI 2.0 test FMUs pendulum_integer_input and pendulum_switch as FMI 3.0
// ones), with the FMI 2.0 host's rules: the trajectories must be the FMI 2.0 FMUs' bit for bit, and
// the same values refused with the same messages -----------------------------------------------

namespace {

using Names = std::vector<std::string>;

// `steps` steps of both simulators from x0 under actions(i); their states must agree bit for bit.
template <typename Actions>
void expect_same_steps(Simulator& a, Simulator& b, const Vector& x0, int steps, Actions actions) {
  a.set_state(x0);
  b.set_state(x0);
  Vector xa(2), xb(2);
  for (int i = 0; i < steps; ++i) {
    a.step(actions(i), xa);
    b.step(actions(i), xb);
    ASSERT_EQ(xa, xb) << "step " << i << " from " << x0.transpose();
  }
  EXPECT_NE(xa, x0);  // it moved
}

}  // namespace

TEST(Fmi3HostDiscreteInputs, Int32ActionsGiveTheFmi2IntegerInputsTrajectoriesAndTheSameRefusals) {
  Fmi3Simulator fmi3(fmu_dir("pendulum_fmi3_integer_input"), "u", Names{"alpha", "alpha_dot"},
                     Names{"alpha0", "alpha_dot0"});
  FmuSimulator fmi2(fmu_dir("pendulum_integer_input"), "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
  const double voltages[] = {-3.0, 3.0, 0.0, 2.0, -5.0, 1.0};  // -5: saturated to -3 by the model
  for (const Vector& x0 : {vec2(-kPi, 0.0), vec2(0.4, 3.0)})
    expect_same_steps(fmi3, fmi2, x0, 240, [&](int i) { return voltages[(i / 20) % 6]; });
  // n_substeps (Int32, fixed) through set_parameter, on both
  fmi3.set_parameter("n_substeps", 3.0);
  fmi2.set_parameter("n_substeps", 3.0);
  expect_same_steps(fmi3, fmi2, vec2(1.0, 0.0), 100, [](int i) { return i % 7 == 0 ? 3.0 : -1.0; });

  Vector next(2);
  fmi3.set_state(vec2(0.0, 0.0));
  fmi2.set_state(vec2(0.0, 0.0));
  for (const double bad : {0.5, 2000000.0, -1000001.0, 1e10}) {
    const std::string m3 = message_of([&] { fmi3.step(bad, next); });
    const std::string m2 = message_of([&] { fmi2.step(bad, next); });
    EXPECT_NE(m3.find("the Int32 input u of FMU 'pendulum_fmi3_integer_input'"), std::string::npos) << m3;
    EXPECT_NE(m3.find("a whole number in [-1000000, 1000000] (its declared min and max)"), std::string::npos) << m3;
    // the same rule, word for word, but the type's and the FMU's names
    std::string as2 = m3;
    as2.replace(as2.find("Int32"), 5, "Integer");
    as2.replace(as2.find("pendulum_fmi3_integer_input"), 27, "pendulum_integer_input");
    EXPECT_EQ(as2, m2);
    EXPECT_THROW(fmi3.step(bad, next), InvalidArgument);
    EXPECT_TRUE(fmi3.initialized());  // refused before the FMU saw it
  }
  for (const double bad : {0.0, 1.5}) {
    const std::string m = message_of([&] { fmi3.set_parameter("n_substeps", bad); });
    EXPECT_NE(m.find("[1, 1000000] (its declared min and max) for the Int32 parameter n_substeps"), std::string::npos)
        << m;
  }
  fmi3.step(1000000.0, next);  // the edge is a value
  EXPECT_TRUE(fmi3.initialized());
}

TEST(Fmi3HostDiscreteInputs, BooleanActionsGiveTheFmi2SwitchsTrajectoriesAndABooleanParameterReachesBoth) {
  Fmi3Simulator fmi3(fmu_dir("pendulum_fmi3_switch"), "u_positive", Names{"alpha", "alpha_dot"},
                     Names{"alpha0", "alpha_dot0"});
  FmuSimulator fmi2(fmu_dir("pendulum_switch"), "u_positive", Names{"alpha", "alpha_dot"},
                    Names{"alpha0", "alpha_dot0"});
  auto real = pendulum2();
  const auto on = [](int i) { return (i / 30) % 2 == 0 ? 1.0 : 0.0; };
  expect_same_steps(fmi3, fmi2, vec2(-kPi, 0.0), 240, on);
  // the bang-bang voltages of the Real-input pendulum
  fmi3.set_state(vec2(-kPi, 0.0));
  real->set_state(vec2(-kPi, 0.0));
  Vector a(2), b(2);
  for (int i = 0; i < 240; ++i) {
    fmi3.step(on(i), a);
    real->step(on(i) == 1.0 ? 3.0 : -3.0, b);
    ASSERT_EQ(a, b) << "step " << i;
  }
  fmi3.set_parameter("reversed", 1.0);  // a fixed Boolean parameter: from the next set_state on
  fmi2.set_parameter("reversed", 1.0);
  expect_same_steps(fmi3, fmi2, vec2(0.3, 0.0), 120, on);
  fmi3.set_state(vec2(0.3, 0.0));
  real->set_state(vec2(0.3, 0.0));
  for (int i = 0; i < 120; ++i) {
    fmi3.step(on(i), a);
    real->step(on(i) == 1.0 ? -3.0 : 3.0, b);  // swapped
    ASSERT_EQ(a, b) << "step " << i;
  }
  for (const double bad : {0.5, 3.0, -1.0}) {
    const std::string m = message_of([&] { fmi3.step(bad, a); });
    EXPECT_NE(m.find("0 (false) or 1 (true) for the Boolean input u_positive of FMU 'pendulum_fmi3_switch'"),
              std::string::npos)
        << m;
    EXPECT_THROW(fmi3.step(bad, a), InvalidArgument);
  }
  const std::string m = message_of([&] { fmi3.set_parameter("reversed", 2.0); });
  EXPECT_NE(m.find("for the Boolean parameter reversed"), std::string::npos) << m;
  EXPECT_TRUE(fmi3.initialized());
}

TEST(Fmi3HostDiscreteInputs, StepWithAnInt32OrBooleanInputAllocatesNothing) {
  Fmi3Simulator levels(fmu_dir("pendulum_fmi3_integer_input"), "u", Names{"alpha", "alpha_dot"},
                       Names{"alpha0", "alpha_dot0"});
  Fmi3Simulator bang(fmu_dir("pendulum_fmi3_switch"), "u_positive", Names{"alpha", "alpha_dot"},
                     Names{"alpha0", "alpha_dot0"});
  levels.set_state(vec2(1.0, 0.0));
  bang.set_state(vec2(1.0, 0.0));
  Vector next(2);
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 500; ++i) {
    levels.step(i % 2 ? 3.0 : -3.0, next);
    bang.step(i % 2, next);
  }
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
}

// Inputs of types the host does not set: refused before the library is loaded, naming the FMU, the
// variable and the rule.
TEST(Fmi3HostDiscreteInputs, StringBinaryAndFloat32InputsAreRefusedNamingTheVariableAndTheRule) {
  const fs::path dir = scratch("fmi3_unsupported_inputs");
  write(dir / "modelDescription.xml", fmi3_xml(R"(
    <String name="text" valueReference="0" causality="input"><Start value=""/></String>
    <Binary name="blob" valueReference="1" causality="input"/>
    <Float32 name="single" valueReference="2" causality="input" start="0"/>
    <Int16 name="level" valueReference="3" causality="input" start="0"/>
    <Float64 name="x" valueReference="4" causality="output"/>
    <Float64 name="x0" valueReference="5" causality="parameter" variability="fixed" start="0"/>
  )"));
  for (const char* input : {"text", "blob", "single"}) {
    const std::string m = message_of([&] { Fmi3Simulator(dir.string(), input, Names{"x"}, Names{"x0"}); });
    EXPECT_NE(m.find("FMU 'm'"), std::string::npos) << m;
    EXPECT_NE(m.find(std::string("'") + input + "' is of type"), std::string::npos) << m;
    EXPECT_NE(m.find("which the native FMI 3.0 host does not set"), std::string::npos) << m;
    EXPECT_NE(m.find("(such inputs: level (Int16))"), std::string::npos) << m;  // Int16 is one it sets
  }
  fs::remove_all(dir);
}

// --- fmi3DoStep outcomes the pendulum never produces (the fake FMU of fake_fmu3.c) ----------

namespace {

// A fresh FMI 3.0 FMU folder around the fake library, and the library's call counts.
class FakeFmu3 {
 public:
  explicit FakeFmu3(const std::string& name) : dir_(scratch("fake3_" + name)) {
    write(dir_ / "modelDescription.xml", fmi3_xml(R"(
    <Float64 name="u" valueReference="0" causality="input" start="0"/>
    <Float64 name="x" valueReference="1" causality="output"/>
    <Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="outcome" valueReference="3" causality="parameter" variability="tunable" start="0"/>
    )", R"(<CoSimulation modelIdentifier="fake_fmu3"/><DefaultExperiment stepSize="0.5"/>)"));
    const fs::path library = dir_ / "binaries/x86_64-linux/fake_fmu3.so";
    fs::create_directories(library.parent_path());
    fs::copy_file(LSPI_TEST_FAKE_FMU3, library);
    // Loaded here too, so that the counts survive the host's dlclose (the same copy of the library).
    handle_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle_ == nullptr) throw std::runtime_error(std::string("dlopen: ") + dlerror());
    void* address = dlsym(handle_, "lspi_fake_fmu3_calls");
    if (address == nullptr) throw std::runtime_error("the fake FMU exports no lspi_fake_fmu3_calls");
    std::memcpy(&calls_, &address, sizeof address);
  }
  ~FakeFmu3() {
    dlclose(handle_);
    fs::remove_all(dir_);
  }
  FakeFmu3(const FakeFmu3&) = delete;
  FakeFmu3& operator=(const FakeFmu3&) = delete;

  std::unique_ptr<Fmi3Simulator> simulator() const {
    return std::make_unique<Fmi3Simulator>(dir_.string(), "u", std::vector<std::string>{"x"},
                                           std::vector<std::string>{"x0"});
  }
  int calls(const char* name) const { return calls_(name); }

 private:
  fs::path dir_;
  void* handle_ = nullptr;
  int (*calls_)(const char*) = nullptr;
};

}  // namespace

// Every FMI 3.0 integer type as the input u of the fake FMU (whose setters store u as a double and
// integrate x' = u over the 0.5 s step): the type's range is the default range (64-bit ones cut to
// [-2^53, 2^53], where every whole number is a double), a declared min/max narrows it, and the
// value reaches the FMU through the type's setter unchanged (read back as x = 0.5 u).
TEST(Fmi3HostCalls, EveryIntegerTypeTakesTheWholeNumbersOfItsRangeThroughItsSetter) {
  struct Case {
    const char* type;
    double low, high;
  };
  const double exact = 9007199254740992.0;  // 2^53
  const Case cases[] = {{"Int8", -128, 127},           {"UInt8", 0, 255},        {"Int16", -32768, 32767},
                        {"UInt16", 0, 65535},          {"Int32", -2147483648.0, 2147483647.0},
                        {"UInt32", 0, 4294967295.0},   {"Int64", -exact, exact}, {"UInt64", 0, exact}};
  const fs::path dir = scratch("fake3_integer_types");
  const fs::path library = dir / "binaries/x86_64-linux/fake_fmu3.so";
  fs::create_directories(library.parent_path());
  fs::copy_file(LSPI_TEST_FAKE_FMU3, library);
  for (const Case& c : cases) {
    for (const bool declared : {false, true}) {
      // a declared min inside the type's range (an unsigned type's min of -3 is refused: see below)
      const double declared_low = c.low < 0.0 ? -3.0 : 1.0;
      const std::string range = declared ? std::string(R"( min=")") + (c.low < 0.0 ? "-3" : "1") + R"(" max="7")" : "";
      write(dir / "modelDescription.xml", fmi3_xml(std::string(R"(<)") + c.type +
                                                       R"( name="u" valueReference="0" causality="input" variability="discrete" start="0")" +
                                                       range + R"(/>
    <Float64 name="x" valueReference="1" causality="output"/>
    <Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="0"/>)",
                                                   R"(<CoSimulation modelIdentifier="fake_fmu3"/><DefaultExperiment stepSize="0.5"/>)"));
      Fmi3Simulator sim(dir.string(), "u", Names{"x"}, Names{"x0"});
      const double low = declared ? declared_low : c.low, high = declared ? 7.0 : c.high;
      Vector x(1);
      for (const double u : {low, high}) {
        sim.set_state(Vector::Zero(1));
        sim.step(u, x);
        EXPECT_EQ(x[0], 0.5 * u) << c.type << " u = " << u;
      }
      for (const double bad : {low - 1.0, high + 1.0, 0.5}) {
        if (std::fabs(bad) > exact - 1.0) continue;  // 2^53 + 1 is no double: tested as 2^53 + 2 below
        const std::string m = message_of([&] { sim.step(bad, x); });
        EXPECT_NE(m.find(std::string("for the ") + c.type + " input u of FMU 'm'"), std::string::npos) << m;
        EXPECT_NE(m.find(declared ? "(its declared min and max)" : "(the range of"), std::string::npos) << m;
      }
      if (high == exact) {
        EXPECT_THROW(sim.step(exact + 2.0, x), InvalidArgument);
      }
      if (low == -exact) {
        EXPECT_THROW(sim.step(-exact - 2.0, x), InvalidArgument);
      }
      EXPECT_TRUE(sim.initialized()) << c.type;
    }
    // A bound outside the type's range is refused, as the schema (and so fmpy) refuses it.
    write(dir / "modelDescription.xml", fmi3_xml(std::string(R"(<)") + c.type +
                                                     R"( name="u" valueReference="0" causality="input" variability="discrete" start="0" min="-129" max="18446744073709551616"/>
    <Float64 name="x" valueReference="1" causality="output"/>
    <Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="0"/>)",
                                                 R"(<CoSimulation modelIdentifier="fake_fmu3"/><DefaultExperiment stepSize="0.5"/>)"));
    const std::string m = message_of([&] { Fmi3Simulator sim(dir.string(), "u", Names{"x"}, Names{"x0"}); });
    EXPECT_NE(m.find(std::string("outside the ") + c.type + " range ["), std::string::npos) << m;
  }
  fs::remove_all(dir);
}

TEST(Fmi3HostCalls, AHealthyStepAndTheDestructorTerminateAndFreeOnce) {
  FakeFmu3 fake("healthy");
  auto sim = fake.simulator();
  sim->set_state(Vector::Constant(1, 1.0));
  Vector next(1);
  sim->step(2.0, next);
  EXPECT_EQ(next[0], 2.0);  // x + h u = 1 + 0.5 * 2
  EXPECT_EQ(sim->time(), 0.5);
  sim.reset();
  EXPECT_EQ(fake.calls("fmi3Terminate"), 1);
  EXPECT_EQ(fake.calls("fmi3FreeInstance"), 1);
}

TEST(Fmi3HostCalls, TerminateSimulationAndEarlyReturnAreFailuresNamingTheOutcome) {
  FakeFmu3 fake("outcomes");
  auto sim = fake.simulator();
  Vector next(1);
  sim->set_parameter("outcome", 1.0);
  sim->set_state(Vector::Constant(1, 0.0));
  const std::string terminate = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(terminate.find("fmi3DoStep asked to terminate the simulation at t = 0 s"), std::string::npos) << terminate;
  EXPECT_FALSE(sim->initialized());
  sim->set_parameter("outcome", 2.0);
  sim->set_state(Vector::Constant(1, 0.0));
  const std::string early = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(early.find("fmi3DoStep returned early at t = 0 s (step size 0.5 s, last successful time 0.25 s)"),
            std::string::npos)
      << early;
  sim->set_parameter("outcome", 3.0);
  sim->set_state(Vector::Constant(1, 0.0));
  const std::string error = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(error.find("fmi3DoStep returned fmi3Error at t = 0 s"), std::string::npos) << error;
  EXPECT_NE(error.find("The FMU logged: fake: the step fails as asked"), std::string::npos) << error;
  sim->set_parameter("outcome", 0.0);
  sim->set_state(Vector::Constant(1, 0.0));  // each failure leaves a new episode possible
  sim->step(1.0, next);
  EXPECT_EQ(next[0], 0.5);
}

TEST(Fmi3HostCalls, AfterFmi3FatalTheHostCallsNoFmiFunctionNotEvenFreeInstance) {
  FakeFmu3 fake("fatal");
  auto sim = fake.simulator();
  sim->set_parameter("outcome", 4.0);
  sim->set_state(Vector::Constant(1, 0.0));
  Vector next(1);
  const std::string fatal = message_of([&] { sim->step(1.0, next); });
  EXPECT_NE(fatal.find("returned fmi3Fatal"), std::string::npos) << fatal;
  EXPECT_NE(fatal.find("create a new Fmi3Simulator"), std::string::npos) << fatal;
  EXPECT_THROW(sim->set_state(Vector::Constant(1, 0.0)), FmuError);
  sim.reset();
  EXPECT_EQ(fake.calls("after fatal"), 0);
  EXPECT_EQ(fake.calls("fmi3FreeInstance"), 0);
}

// --- several Float64 inputs on the native FMI 3.0 host ----------------------------------------
//
// tests/fmus/arm_fmi3 is the shipped arm's table and equations (plants/two_link_arm/arm_model.h)
// built with the FMI 3.0 wrapper; both wrappers integrate with plant_integrate.h, so the FMI 3.0
// vector host must give the FMI 2.0 vector host's arm trajectories bit for bit.
TEST(Fmi3VectorHost, TheArmAsFmi3GivesTheFmi2ArmsTrajectoriesBitForBit) {
  const std::vector<std::string> outs{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"};
  const std::vector<std::string> starts{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"};
  Fmi3VectorSimulator v3(fmu_dir("arm_fmi3"), {"tau1", "tau2"}, outs, starts);
  FmuVectorSimulator v2(fmu_dir("two_link_arm"), {"tau1", "tau2"}, outs, starts);
  EXPECT_EQ(v3.action_dim(), 2);
  EXPECT_EQ(v3.state_dim(), 4);
  EXPECT_EQ(v3.step_size(), 0.05);
  EXPECT_EQ(v3.inputs(), (std::vector<std::string>{"tau1", "tau2"}));
  Vector a(4), b(4);
  for (const Eigen::Vector4d& x : {Eigen::Vector4d(0.0, 0.0, 0.0, 0.0), Eigen::Vector4d(1.0, -2.0, -0.5, 3.0),
                                   Eigen::Vector4d(-3.0, 6.0, 2.5, -6.0)}) {
    v3.set_state(x);
    v2.set_state(x);
    for (int i = 0; i < 120; ++i) {
      const Eigen::Vector2d tau(2.0 * std::sin(i / 7.0), -1.3 * std::cos(i / 5.0));  // saturating at times
      v3.step(tau, a);
      v2.step(tau, b);
      ASSERT_EQ(a, b) << "step " << i << " from " << x.transpose();
    }
    EXPECT_EQ(v3.time(), v2.time());
  }
  EXPECT_NE(a, Vector::Zero(4));  // the arm moved
  const long long before = lspi_test::heap_allocations();
  for (int i = 0; i < 100; ++i) v3.step(Eigen::Vector2d(0.3, -0.2), a);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
  // A parameter (tunable Float64, and the fixed Int32 n_substeps at the next episode) reaches both alike.
  v3.set_parameter("b1", 0.3);
  v2.set_parameter("b1", 0.3);
  v3.set_parameter("n_substeps", 3);
  v2.set_parameter("n_substeps", 3);
  v3.set_state(Eigen::Vector4d(0.5, 1.0, 0.0, -1.0));
  v2.set_state(Eigen::Vector4d(0.5, 1.0, 0.0, -1.0));
  for (int i = 0; i < 20; ++i) {
    v3.step(Eigen::Vector2d(0.5, 0.5), a);
    v2.step(Eigen::Vector2d(0.5, 0.5), b);
    ASSERT_EQ(a, b) << "step " << i << " with b1 = 0.3, 3 sub-steps";
  }
  // Bad actions are refused before the FMU, naming "action"; the episode goes on unchanged.
  const double t = v3.time();
  EXPECT_NE(message_of([&] { v3.step(Vector::Zero(3), a); }).find("action"), std::string::npos);
  EXPECT_THROW(v3.step(Eigen::Vector2d(0.0, std::nan("")), a), InvalidArgument);
  EXPECT_EQ(v3.time(), t);
  v3.step(Eigen::Vector2d(0.5, 0.5), a);
  v2.step(Eigen::Vector2d(0.5, 0.5), b);
  EXPECT_EQ(a, b);
}

TEST(Fmi3VectorHost, BadInputsAreRefusedAndDeclaredRangesChecked) {
  const std::string dir = fmu_dir("arm_fmi3");
  const std::vector<std::string> outs{"alpha1", "alpha1_dot", "alpha2", "alpha2_dot"};
  const std::vector<std::string> starts{"alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0"};
  // Not an input: InvalidArgument naming "inputs" and listing the Float64 inputs.
  const std::string m = message_of([&] { Fmi3VectorSimulator s(dir, {"tau1", "alpha1"}, outs, starts); });
  EXPECT_NE(m.find("inputs"), std::string::npos) << m;
  EXPECT_NE(m.find("tau2 (Float64)"), std::string::npos) << m;
  EXPECT_THROW(Fmi3VectorSimulator(dir, {}, outs, starts), InvalidArgument);
  const std::string twice = message_of([&] { Fmi3VectorSimulator s(dir, {"tau1", "tau1"}, outs, starts); });
  EXPECT_NE(twice.find("distinct input variables"), std::string::npos) << twice;
  // An FMI 2.0 FMU is not for this host: FmuError, as for Fmi3Simulator.
  EXPECT_THROW(Fmi3VectorSimulator(fmu_dir("two_link_arm"), {"tau1", "tau2"}, outs, starts), FmuError);
  // A declared range on one input is checked there, before the FMU, as on the other hosts.
  const std::string bounded = lspi_test::with_attributes(dir, "bounds_arm_fmi3", "tau2", "min=\"-0.5\" max=\"0.5\"");
  Fmi3VectorSimulator limited(bounded, {"tau1", "tau2"}, outs, starts);
  Fmi3VectorSimulator plain(dir, {"tau1", "tau2"}, outs, starts);
  Vector a(4), b(4);
  limited.set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  plain.set_state(Eigen::Vector4d(0.2, 0.0, -0.2, 0.0));
  limited.step(Eigen::Vector2d(3.0, 0.5), a);  // tau1 declares no range: any finite value
  plain.step(Eigen::Vector2d(3.0, 0.5), b);
  const std::string r = message_of([&] { limited.step(Eigen::Vector2d(0.0, -0.75), a); });
  EXPECT_NE(r.find("input 'tau2'"), std::string::npos) << r;
  EXPECT_NE(r.find("[-0.5, 0.5]"), std::string::npos) << r;
  EXPECT_NE(r.find("action"), std::string::npos) << r;
  EXPECT_EQ(limited.time(), plain.time());  // refused before any FMI call
  limited.step(Eigen::Vector2d(0.1, -0.4), a);
  plain.step(Eigen::Vector2d(0.1, -0.4), b);
  EXPECT_EQ(a, b);
  // An agent's box against the declared ranges, before any step (what learn checks up front).
  limited.check_action_box(Eigen::Vector2d(-3.0, -0.5), Eigen::Vector2d(3.0, 0.5));  // within: accepted
  const std::string box = message_of([&] { limited.check_action_box(Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(1.0, 1.0)); });
  EXPECT_NE(box.find("agent"), std::string::npos) << box;
  EXPECT_NE(box.find("input 'tau2'"), std::string::npos) << box;
  EXPECT_NE(box.find("got [-1, 1]"), std::string::npos) << box;
  plain.check_action_box(Eigen::Vector2d(-1e6, -1e6), Eigen::Vector2d(1e6, 1e6));  // no declared range
  EXPECT_THROW(limited.check_action_box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
  fs::remove_all(bounded);
  // One Float64 input: the same numbers as Fmi3Simulator (the shared step).
  Fmi3VectorSimulator one(fmu_dir("pendulum_fmi3"), {"u"}, {"alpha", "alpha_dot"}, {"alpha0", "alpha_dot0"});
  auto single = pendulum3();
  Vector p(2), q(2);
  one.set_state(vec2(-kPi, 0.0));
  single->set_state(vec2(-kPi, 0.0));
  for (int i = 0; i < 50; ++i) {
    one.step(Vector::Constant(1, 2.0 * std::sin(i / 9.0)), p);
    single->step(2.0 * std::sin(i / 9.0), q);
    ASSERT_EQ(p, q) << "step " << i;
  }
}
