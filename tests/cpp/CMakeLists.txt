# C++ tests (GoogleTest from Debian's libgtest-dev; nothing is fetched).
find_package(GTest REQUIRED)
include(GoogleTest)

# The library once more, compiled with EIGEN_RUNTIME_NO_MALLOC so that tests can forbid Eigen heap
# allocation around the per-step update (Eigen's check lives in code inlined into the library).
get_target_property(LSPI_SOURCES lspi SOURCES)
list(TRANSFORM LSPI_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/cpp/)
add_library(lspi_checked STATIC ${LSPI_SOURCES})
target_include_directories(lspi_checked PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include ${PROJECT_BINARY_DIR}/cpp/generated)
target_link_libraries(lspi_checked PUBLIC Eigen3::Eigen)
target_compile_features(lspi_checked PUBLIC cxx_std_17)
target_compile_definitions(lspi_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
# Eigen reports a forbidden allocation through eigen_assert, which NDEBUG (Release) disables.
target_compile_options(lspi_checked PUBLIC -UNDEBUG)

add_executable(lspi_tests
  test_chebyshev.cpp
  test_kernel_features.cpp
  test_sparsification.cpp
  test_td_system.cpp
  test_agents.cpp
  test_learning.cpp
  test_allocation.cpp
)
target_link_libraries(lspi_tests PRIVATE lspi_checked GTest::gtest GTest::gtest_main)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_tests PRIVATE -Wall -Wextra)
endif()
gtest_discover_tests(lspi_tests DISCOVERY_TIMEOUT 60)
