// Snapshot resets of the native FMI 2.0 co-simulation host (FmuSimulator::set_fmu_state_resets,
// cpp/src/fmi2_start_snapshots.hpp) against tests/fmus/pendulum_fmu_state: the shipped pendulum
// (same table, equations and wrapper) declaring canGetAndSetFMUstate="true". A restored start must
// give exactly the trajectory of the reset path, which the shipped pendulum (no snapshots) runs.
#include "lspi/fmi_host.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace lspi;
using lspi_test::kPi;
using lspi_test::message_of;
using lspi_test::vec2;

namespace {

using Names = std::vector<std::string>;

std::unique_ptr<FmuSimulator> pendulum(const std::string& dir) {
  return std::make_unique<FmuSimulator>(dir, "u", Names{"alpha", "alpha_dot"}, Names{"alpha0", "alpha_dot0"});
}

// 120 steps from x0 under a swinging input (saturating at both ends), one column per step.
Matrix trajectory(FmuSimulator& sim, const Vector& x0) {
  Matrix out(2, 120);
  sim.set_state(x0);
  Vector next(2);
  for (Index i = 0; i < out.cols(); ++i) {
    sim.step(4.0 * std::sin(0.05 * static_cast<double>(i)), next);
    out.col(i) = next;
  }
  return out;
}

}  // namespace

TEST(FmuHostSnapshots, RestoredStartsGiveTheResetPathsTrajectoriesBitForBit) {
  const std::string with = lspi_test::required_fmu_dir("pendulum_fmu_state");
  const std::string without = lspi_test::required_fmu_dir("dc_motor_pendulum");
  auto snap = pendulum(with);
  auto plain = pendulum(without);
  EXPECT_TRUE(snap->model_description().can_get_and_set_fmu_state);
  EXPECT_FALSE(snap->fmu_state_resets());  // off by default (measured: no gain in this host)
  snap->set_fmu_state_resets(true);
  EXPECT_TRUE(snap->fmu_state_resets());
  EXPECT_FALSE(plain->fmu_state_resets());
  const std::vector<Vector> starts{vec2(-kPi, 0.0), vec2(0.3, -2.0), vec2(-0.0, 0.0), vec2(0.0, 0.0)};
  for (int round = 0; round < 4; ++round) {
    for (std::size_t k = 0; k < starts.size(); ++k) {
      ASSERT_EQ(trajectory(*snap, starts[k]), trajectory(*plain, starts[k])) << "round " << round << " start " << k;
      // a start seen once between them (as a random training start is) changes nothing
      const Vector once = vec2(0.1 * round + 0.01 * static_cast<double>(k), 1.0);
      ASSERT_EQ(trajectory(*snap, once), trajectory(*plain, once));
    }
  }
  // each fixed start has its snapshot from its second use (0.0 and -0.0 are two states); the
  // starts used once have none
  EXPECT_EQ(snap->fmu_state_snapshots(), 4);
  EXPECT_EQ(snap->time(), plain->time());

  // a parameter change forgets them: the trajectories follow the new value on both paths
  snap->set_parameter("b", 1e-4);
  plain->set_parameter("b", 1e-4);
  EXPECT_EQ(snap->fmu_state_snapshots(), 0);
  for (int round = 0; round < 3; ++round) ASSERT_EQ(trajectory(*snap, starts[1]), trajectory(*plain, starts[1]));
  EXPECT_EQ(snap->fmu_state_snapshots(), 1);

  // off: the reset path again, same numbers
  snap->set_fmu_state_resets(false);
  EXPECT_EQ(snap->fmu_state_snapshots(), 0);
  EXPECT_EQ(trajectory(*snap, starts[1]), trajectory(*plain, starts[1]));
}

TEST(FmuHostSnapshots, AnFmuThatDoesNotDeclareTheCapabilityRefusesThem) {
  auto plain = pendulum(lspi_test::required_fmu_dir("dc_motor_pendulum"));
  const std::string m = message_of([&] { plain->set_fmu_state_resets(true); });
  EXPECT_NE(m.find("canGetAndSetFMUstate"), std::string::npos) << m;
  EXPECT_NE(m.find("dc_motor_pendulum"), std::string::npos) << m;
  EXPECT_THROW(plain->set_fmu_state_resets(true), InvalidArgument);
  EXPECT_FALSE(plain->fmu_state_resets());
}

#ifdef LSPI_TEST_FAKE_FMU
// An FMU that declares canGetAndSetFMUstate but has no such functions (the fake FMU of
// fake_fmu.c, which has only the other FMI 2.0 functions): an FmuError naming the function, at
// construction.
TEST(FmuHostSnapshots, AnFmuThatLiesAboutTheCapabilityIsAnFmuErrorNamingTheCall) {
  const auto dir = lspi_test::scratch("lying_fmu_state");
  lspi_test::write(dir / "modelDescription.xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fake" guid="{fake}">
  <CoSimulation modelIdentifier="fake_fmu" canGetAndSetFMUstate="true"/>
  <DefaultExperiment stepSize="0.5"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="2" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
)");
  std::filesystem::create_directories(dir / "binaries/linux64");
  std::filesystem::copy_file(LSPI_TEST_FAKE_FMU, dir / "binaries/linux64/fake_fmu.so");
  const std::string m = message_of([&] { FmuSimulator sim(dir.string(), "u", {"x"}, {"x0"}); });
  EXPECT_NE(m.find("fmi2GetFMUstate"), std::string::npos) << m;
  EXPECT_NE(m.find("fake"), std::string::npos) << m;
  std::filesystem::remove_all(dir);
}
#endif

// --- an Integer input (tests/fmus/pendulum_integer_input: the shipped pendulum whose voltage is an
// Integer) ---------------------------------------------------------------------------------------

TEST(FmuHostIntegerInput, IntegralActionsGiveTheRealInputPlantsTrajectoriesBitForBit) {
  FmuSimulator levels(lspi_test::required_fmu_dir("pendulum_integer_input"), "u", Names{"alpha", "alpha_dot"},
                      Names{"alpha0", "alpha_dot0"});
  auto shipped = pendulum(lspi_test::required_fmu_dir("dc_motor_pendulum"));
  const std::vector<double> voltages{-3.0, 3.0, 0.0, 2.0, -5.0, 1.0};  // -5: saturated to -3 by the model
  for (const Vector& start : {vec2(-kPi, 0.0), vec2(0.4, 3.0)}) {
    levels.set_state(start);
    shipped->set_state(start);
    Vector a(2), b(2);
    for (int i = 0; i < 240; ++i) {
      const double u = voltages[static_cast<std::size_t>(i / 20) % voltages.size()];
      levels.step(u, a);
      shipped->step(u, b);
      ASSERT_EQ(a, b) << "step " << i;
    }
  }
}

TEST(FmuHostIntegerInput, ANonIntegralActionIsRefusedNamingTheInput) {
  FmuSimulator levels(lspi_test::required_fmu_dir("pendulum_integer_input"), "u", Names{"alpha", "alpha_dot"},
                      Names{"alpha0", "alpha_dot0"});
  levels.set_state(vec2(0.0, 0.0));
  Vector next(2);
  for (const double bad : {0.5, 1e10, -3.000001}) {
    const std::string m = message_of([&] { levels.step(bad, next); });
    EXPECT_NE(m.find("Integer input u"), std::string::npos) << m;
    EXPECT_NE(m.find("pendulum_integer_input"), std::string::npos) << m;
    EXPECT_THROW(levels.step(bad, next), InvalidArgument);
  }
  levels.step(2.0, next);  // the instance is still usable
  EXPECT_TRUE(levels.initialized());
}

// A Boolean input (tests/fmus/pendulum_switch: +u_max when true, -u_max when false): actions 1 and 0
// give the Real-input pendulum's trajectories under +3 V and -3 V; any other action is refused.
TEST(FmuHostBooleanInput, ZeroAndOneGiveTheRealInputPlantsBangBangTrajectories) {
  FmuSimulator bang(lspi_test::required_fmu_dir("pendulum_switch"), "u_positive", Names{"alpha", "alpha_dot"},
                    Names{"alpha0", "alpha_dot0"});
  auto shipped = pendulum(lspi_test::required_fmu_dir("dc_motor_pendulum"));
  bang.set_state(vec2(-kPi, 0.0));
  shipped->set_state(vec2(-kPi, 0.0));
  Vector a(2), b(2);
  for (int i = 0; i < 240; ++i) {
    const bool positive = (i / 30) % 2 == 0;
    bang.step(positive ? 1.0 : 0.0, a);
    shipped->step(positive ? 3.0 : -3.0, b);
    ASSERT_EQ(a, b) << "step " << i;
  }
  for (const double bad : {0.5, 3.0, -1.0}) {
    const std::string m = message_of([&] { bang.step(bad, a); });
    EXPECT_NE(m.find("Boolean input u_positive"), std::string::npos) << m;
    EXPECT_THROW(bang.step(bad, a), InvalidArgument);
  }
}

// The declared min and max of an Integer input are checked at every step, before the value reaches
// the FMU (as lspi.plants.FmuPlant does): pendulum_integer_input declares u in [-1000000, 1000000],
// which the FMU itself would refuse with fmi2Error, ending the episode.
TEST(FmuHostIntegerInput, AnActionOutsideTheDeclaredMinMaxIsRefusedBeforeItReachesTheFmu) {
  FmuSimulator levels(lspi_test::required_fmu_dir("pendulum_integer_input"), "u", Names{"alpha", "alpha_dot"},
                      Names{"alpha0", "alpha_dot0"});
  levels.set_state(vec2(0.3, -1.0));
  Vector next(2);
  for (const double bad : {2000000.0, -1000001.0, 2147483648.0}) {
    const std::string m = message_of([&] { levels.step(bad, next); });
    EXPECT_NE(m.find("Integer input u of FMU 'pendulum_integer_input'"), std::string::npos) << m;
    EXPECT_NE(m.find("[-1000000, 1000000] (its declared min and max)"), std::string::npos) << m;
    EXPECT_THROW(levels.step(bad, next), InvalidArgument);
    EXPECT_TRUE(levels.initialized()) << "the FMU saw the value: its fmi2Error ended the episode";
  }
  EXPECT_NE(message_of([&] { levels.step(2000000.0, next); }).find("got 2000000"), std::string::npos);
  EXPECT_NEAR(levels.time(), 0.0, 0.0);  // no step was taken
  levels.step(1000000.0, next);          // the edges are values (saturated to 3 V by the model)
  levels.step(-1000000.0, next);
  EXPECT_DOUBLE_EQ(levels.time(), 2 * levels.step_size());
}

// set_parameter of an Integer parameter (n_substeps, fixed: it reaches the FMU at the next
// set_state) and of a Boolean one (pendulum_switch's reversed): checked by the input rules (a whole
// number in the declared range; 0 or 1), kept across fmi2Reset like a Real one.
TEST(FmuHostParameters, IntegerAndBooleanParametersAreCheckedAndReachTheFmu) {
  const std::string shipped = lspi_test::required_fmu_dir("dc_motor_pendulum");
  auto four = pendulum(shipped);
  auto quarter = std::make_unique<FmuSimulator>(shipped, "u", Names{"alpha", "alpha_dot"},
                                                Names{"alpha0", "alpha_dot0"}, 0.005 / 4);
  four->set_parameter("n_substeps", 4.0);
  const Matrix with_four = trajectory(*four, vec2(0.2, 1.0));
  // Four RK4 sub-steps per period are four periods of a quarter (up to alpha's wrapping after each).
  quarter->set_state(vec2(0.2, 1.0));
  Vector next(2);
  for (Index i = 0; i < with_four.cols(); ++i) {
    for (int k = 0; k < 4; ++k) quarter->step(4.0 * std::sin(0.05 * static_cast<double>(i)), next);
    ASSERT_NEAR((with_four.col(i) - next).cwiseAbs().maxCoeff(), 0.0, 1e-12) << "step " << i;
  }
  auto one = pendulum(shipped);
  EXPECT_GT((trajectory(*one, vec2(0.2, 1.0)) - with_four).cwiseAbs().maxCoeff(), 1e-9);  // it changed something
  EXPECT_EQ(trajectory(*four, vec2(0.2, 1.0)), with_four);  // kept across fmi2Reset

  for (const double bad : {0.0, 2.5, 1e7}) {  // declared min 1, max 1000000
    const std::string m = message_of([&] { four->set_parameter("n_substeps", bad); });
    EXPECT_NE(m.find("value of parameter n_substeps"), std::string::npos) << m;
    EXPECT_NE(m.find("[1, 1000000] (its declared min and max) for the Integer parameter n_substeps of FMU "
                     "'dc_motor_pendulum'"),
              std::string::npos)
        << m;
  }
  EXPECT_EQ(trajectory(*four, vec2(0.2, 1.0)), with_four);  // a refused value changes nothing

  FmuSimulator bang(lspi_test::required_fmu_dir("pendulum_switch"), "u_positive", Names{"alpha", "alpha_dot"},
                    Names{"alpha0", "alpha_dot0"});
  auto real = pendulum(shipped);
  bang.set_parameter("reversed", 1.0);  // true swaps the voltages: 1 gives -3 V
  bang.set_state(vec2(-kPi, 0.0));
  real->set_state(vec2(-kPi, 0.0));
  Vector a(2), b(2);
  for (int i = 0; i < 120; ++i) {
    const bool on = (i / 30) % 2 == 0;
    bang.step(on ? 1.0 : 0.0, a);
    real->step(on ? -3.0 : 3.0, b);
    ASSERT_EQ(a, b) << "step " << i;
  }
  const std::string m = message_of([&] { bang.set_parameter("reversed", 0.5); });
  EXPECT_NE(m.find("0 (false) or 1 (true) for the Boolean parameter reversed of FMU 'pendulum_switch'"),
            std::string::npos)
      << m;
  const std::string input = message_of([&] { bang.set_parameter("u_positive", 1.0); });
  EXPECT_NE(input.find("'u_positive' has causality input"), std::string::npos) << input;
}
