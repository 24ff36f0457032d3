// A test that always skips, for the ctest checks of test_main.cpp's LSPI_FAIL_ON_SKIP in
// tests/cpp/CMakeLists.txt (it is not one of the discovered tests).
#include <gtest/gtest.h>

TEST(FailOnSkip, SkipsOnPurpose) { GTEST_SKIP() << "on purpose"; }
