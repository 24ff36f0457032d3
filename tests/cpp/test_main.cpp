// main() of the C++ test executables: GoogleTest's own, plus LSPI_FAIL_ON_SKIP. With
// LSPI_FAIL_ON_SKIP=1 (set by scripts/test.sh, hence by CI) a skipped test (GTEST_SKIP) fails,
// saying why it skipped: in CI everything is built and installed, so a skip means a missing step
// (e.g. the plant FMUs were not built), not a test that does not apply. Without it a skip stays a
// skip, which ctest reports as "Skipped" (gtest_discover_tests' SKIP_REGULAR_EXPRESSION).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

class FailOnSkip final : public testing::EmptyTestEventListener {
  // End events reach the listeners in reverse order, so this one, appended last, adds its failure
  // before the result printer reports the test (as FAILED, not SKIPPED).
  void OnTestEnd(const testing::TestInfo& test) override {
    const testing::TestResult& result = *test.result();
    if (!result.Skipped()) return;
    std::string why;
    for (int i = 0; i < result.total_part_count(); ++i)
      if (result.GetTestPartResult(i).skipped()) why += result.GetTestPartResult(i).message();
    ADD_FAILURE() << "LSPI_FAIL_ON_SKIP=1: this test was skipped: " << why;
  }
};

bool fail_on_skip() {
  const char* value = std::getenv("LSPI_FAIL_ON_SKIP");
  return value != nullptr && *value != '\0' && std::strcmp(value, "0") != 0;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  if (fail_on_skip()) testing::UnitTest::GetInstance()->listeners().Append(new FailOnSkip);
  return RUN_ALL_TESTS();
}
