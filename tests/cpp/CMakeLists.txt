# C++ tests (GoogleTest from Debian's libgtest-dev; nothing is fetched).
find_package(GTest REQUIRED)
include(GoogleTest)

# The library once more, compiled with EIGEN_RUNTIME_NO_MALLOC so that tests can forbid Eigen heap
# allocation around the per-step update (Eigen's check lives in code inlined into the library).
get_target_property(LSPI_SOURCES lspi SOURCES)
list(TRANSFORM LSPI_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/cpp/)
add_library(lspi_checked STATIC ${LSPI_SOURCES})
set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/me_rk4.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(lspi_checked PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include ${PROJECT_BINARY_DIR}/cpp/generated)
target_link_libraries(lspi_checked PUBLIC Eigen3::Eigen)
if(LSPI_WITH_CVODE)  # as cpp/CMakeLists.txt; PUBLIC, so the tests can ask for the CVODE tests
  target_compile_definitions(lspi_checked PUBLIC LSPI_WITH_CVODE)
  target_link_libraries(lspi_checked PUBLIC SUNDIALS::cvode)
endif()
target_compile_features(lspi_checked PUBLIC cxx_std_17)
target_compile_definitions(lspi_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
# Eigen reports a forbidden allocation through eigen_assert, which NDEBUG (Release) disables; the
# hook header routes it to the test support (allocation_counter.cpp), which can turn it into a
# bad_alloc on purpose. PUBLIC, so that every translation unit sees one eigen_assert.
target_compile_options(lspi_checked PUBLIC -UNDEBUG -fopenmp-simd
                       -include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_assert_hook.hpp)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(lspi_checked PUBLIC -Wno-maybe-uninitialized -Wno-stringop-overflow -Wno-stringop-overread)
endif()

# Replaces operator new to count allocations; an object library so that both executables get it.
add_library(lspi_allocation_counter OBJECT allocation_counter.cpp)
target_link_libraries(lspi_allocation_counter PRIVATE lspi_checked)

# main() of every test executable (instead of GTest::gtest_main): LSPI_FAIL_ON_SKIP=1 makes a
# skipped test fail (scripts/test.sh sets it). A new test executable must link it too.
add_library(lspi_test_main OBJECT test_main.cpp)
target_link_libraries(lspi_test_main PRIVATE GTest::gtest)
# Its check: a test that skips stays skipped without LSPI_FAIL_ON_SKIP, and fails (exit status 1,
# the reason printed) with LSPI_FAIL_ON_SKIP=1. Plain tests, so ctest applies no skip regex here.
add_executable(lspi_fail_on_skip_check fail_on_skip_check.cpp $<TARGET_OBJECTS:lspi_test_main>)
target_link_libraries(lspi_fail_on_skip_check PRIVATE GTest::gtest)
add_test(NAME FailOnSkip.WithoutTheVariableASkipStaysASkip
         COMMAND ${CMAKE_COMMAND} -E env --unset=LSPI_FAIL_ON_SKIP $<TARGET_FILE:lspi_fail_on_skip_check>)
set_tests_properties(FailOnSkip.WithoutTheVariableASkipStaysASkip PROPERTIES
                     PASS_REGULAR_EXPRESSION "\\[  SKIPPED \\] 1 test"
                     FAIL_REGULAR_EXPRESSION "FAILED")
add_test(NAME FailOnSkip.WithTheVariableASkipFails
         COMMAND ${CMAKE_COMMAND} -E env LSPI_FAIL_ON_SKIP=1 $<TARGET_FILE:lspi_fail_on_skip_check>)
set_tests_properties(FailOnSkip.WithTheVariableASkipFails PROPERTIES
                     PASS_REGULAR_EXPRESSION "this test was skipped: on purpose.*\\[  FAILED  \\] 1 test, listed below"
                     FAIL_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

add_executable(lspi_tests
  $<TARGET_OBJECTS:lspi_allocation_counter>
  $<TARGET_OBJECTS:lspi_test_main>
  test_chebyshev.cpp
  test_chebyshev_actions.cpp
  test_kernel_features.cpp
  test_compact_kernel.cpp
  test_neighbour_index.cpp
  test_sparse_td_system.cpp
  test_sparsification.cpp
  test_td_system.cpp
  test_agents.cpp
  test_vector_agents.cpp
  test_learning.cpp
  test_running.cpp
  test_declared_task.cpp
  test_population.cpp
  test_agent_file.cpp
  test_allocation.cpp
  test_batch.cpp
)
target_link_libraries(lspi_tests PRIVATE lspi_checked GTest::gtest)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_tests PRIVATE -Wall -Wextra)
endif()
gtest_discover_tests(lspi_tests DISCOVERY_TIMEOUT 60)

# The native FMU hosts (fmi_host.cpp, fmi2_me_host.cpp) in their own executable: they need the plant FMUs, which
# plants/CMakeLists.txt extracts from the packed .fmu exactly as a user would. Without the plants
# (no FMI headers at configure time) the FMU tests skip themselves.
target_link_libraries(lspi_checked PUBLIC ${CMAKE_DL_LIBS})
add_executable(lspi_fmi_tests test_fmi_host.cpp test_fmi_snapshots.cpp test_fmi2_me_host.cpp test_cvode_integrator.cpp test_fmi3_host.cpp $<TARGET_OBJECTS:lspi_allocation_counter>
               $<TARGET_OBJECTS:lspi_test_main>)
target_link_libraries(lspi_fmi_tests PRIVATE lspi_checked GTest::gtest)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_fmi_tests PRIVATE -Wall -Wextra)
endif()
if(TARGET lspi_extracted_fmus)  # the plants were built (FMI headers found at configure time)
  add_dependencies(lspi_fmi_tests lspi_extracted_fmus)
  target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_FMU_DIR="${LSPI_EXTRACTED_FMU_DIR}")
endif()
# A shared library that exports fmi2GetVersion and nothing else of FMI: the host must say which
# function is missing.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/not_an_fmu.c
     "const char* fmi2GetVersion(void) { return \"2.0\"; }\n")
add_library(lspi_test_not_an_fmu MODULE ${CMAKE_CURRENT_BINARY_DIR}/not_an_fmu.c)
add_dependencies(lspi_fmi_tests lspi_test_not_an_fmu)
target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_NOT_AN_FMU="$<TARGET_FILE:lspi_test_not_an_fmu>")
# A complete but trivial FMU library (fake_fmu.c) whose fmi2DoStep fails with a chosen status and
# which counts the FMI calls it receives: what the host calls after fmi2Error and fmi2Fatal. The
# test writes its modelDescription.xml and copies the library into an FMU folder.
add_library(lspi_test_fake_fmu MODULE fake_fmu.c)
add_dependencies(lspi_fmi_tests lspi_test_fake_fmu)
target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_FAKE_FMU="$<TARGET_FILE:lspi_test_fake_fmu>")
# Its FMI 3.0 counterpart (fake_fmu3.c): the outcomes of fmi3DoStep that the pendulum never
# produces (terminateSimulation, earlyReturn, fmi3Error, fmi3Fatal).
add_library(lspi_test_fake_fmu3 MODULE fake_fmu3.c)
set_target_properties(lspi_test_fake_fmu3 PROPERTIES C_STANDARD 99 C_VISIBILITY_PRESET hidden)
add_dependencies(lspi_fmi_tests lspi_test_fake_fmu3)
target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_FAKE_FMU3="$<TARGET_FILE:lspi_test_fake_fmu3>")
gtest_discover_tests(lspi_fmi_tests DISCOVERY_TIMEOUT 60)
