// Small plants and helpers shared by the C++ tests.
#pragma once

#include "lspi/learning.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

namespace lspi_test {

// A point mass to be brought to the origin: x' = x + 0.1 v, v' = v + 0.1 u; r = -(x^2 + 0.1 v^2).
// Smooth, two states, continuous action in [-1, 1]: enough to check that the loop learns.
class PointMass final : public lspi::Environment {
 public:
  lspi::Index state_dim() const override { return 2; }
  void reset(std::uint64_t seed, lspi::VectorRef state) override {
    lspi::Rng rng(seed);
    state_ << rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0);
    state = state_;
  }
  void reset_to(lspi::ConstVectorRef initial, lspi::VectorRef state) override {
    state_ = initial;
    state = state_;
  }
  lspi::StepOutcome step(double action, lspi::VectorRef next) override {
    const double u = std::clamp(action, -1.0, 1.0);
    state_[0] = std::clamp(state_[0] + 0.1 * state_[1], -2.0, 2.0);
    state_[1] = std::clamp(state_[1] + 0.1 * u, -2.0, 2.0);
    next = state_;
    ++steps;
    return {-(state_[0] * state_[0] + 0.1 * state_[1] * state_[1]), false, false};
  }
  long long steps = 0;

 private:
  lspi::Vector state_ = lspi::Vector::Zero(2);
};

constexpr double kPi = 3.14159265358979323846;

inline lspi::Vector vec2(double a, double b) {
  lspi::Vector v(2);
  v << a, b;
  return v;
}

// The message of the exception that f throws, or "(nothing thrown)".
template <typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// A fresh folder under the temporary directory, unique to this test process.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("lspi_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

#ifdef LSPI_TEST_FMU_DIR
// The extracted FMU `name` (plants/CMakeLists.txt builds the plants and test FMUs beside the tests),
// or "" when it is not built.
inline std::string fmu_dir(const char* name) {
  const std::string dir = std::string(LSPI_TEST_FMU_DIR) + "/" + name;
  return std::filesystem::is_regular_file(dir + "/modelDescription.xml") ? dir : std::string();
}

// The same for an FMU that must be there (the test FMUs are always built with the tests, CI has
// fmpy): a missing one is a failure, not a skip.
inline std::string required_fmu_dir(const char* name) {
  const std::string dir = fmu_dir(name);
  if (!dir.empty()) return dir;
  ADD_FAILURE() << "the test FMU " << name << " is not built (configure with fmpy installed)";
  return "/nonexistent";
}

// A copy (in scratch(tag)) of the extracted FMU in `dir` whose variable `name` declares
// `attributes` too (e.g. min="-2" max="2.5"), written right after the start attribute of its
// element (FMI 2.0: the <Real> child; FMI 3.0: the <Float64> element): the same binary with a
// model description as an exporting tool might write it.
inline std::string with_attributes(const std::string& dir, const std::string& tag, const std::string& name,
                                   const std::string& attributes) {
  const std::filesystem::path copy = scratch(tag);
  std::filesystem::copy(dir, copy, std::filesystem::copy_options::recursive);
  const std::filesystem::path xml = copy / "modelDescription.xml";
  std::ifstream in(xml);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("name=\"" + name + "\"");
  const std::size_t start = at == std::string::npos ? at : text.find("start=\"", at);
  const std::size_t end = start == std::string::npos ? start : text.find('"', start + 7);
  if (end == std::string::npos) {
    ADD_FAILURE() << "no start attribute of " << name << " in " << dir;
    return dir;
  }
  text.insert(end + 1, " " + attributes);
  std::ofstream(xml, std::ios::trunc) << text;
  return copy.string();
}

// Skips the test when the FMU `name` is not built.
#define REQUIRE_FMU(variable, name)                                                              \
  const std::string variable = lspi_test::fmu_dir(name);                                         \
  if (variable.empty())                                                                          \
  GTEST_SKIP() << "the plant FMU " name " is not built (configure with fmpy installed so that " \
                  "plants/ builds, or LSPI_FMI_HEADERS_DIR set)"
#endif

}  // namespace lspi_test
