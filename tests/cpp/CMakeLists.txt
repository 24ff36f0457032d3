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
target_compile_options(lspi_checked PUBLIC -UNDEBUG -fopenmp-simd)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(lspi_checked PUBLIC -Wno-maybe-uninitialized -Wno-stringop-overflow -Wno-stringop-overread)
endif()

# Replaces operator new to count allocations; an object library so that both executables get it.
add_library(lspi_allocation_counter OBJECT allocation_counter.cpp)

add_executable(lspi_tests
  $<TARGET_OBJECTS:lspi_allocation_counter>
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

# The native FMU host (fmi_host.cpp) in its own executable: it needs the plant FMUs, which
# plants/CMakeLists.txt extracts from the packed .fmu exactly as a user would. Without the plants
# (no FMI headers at configure time) the FMU tests skip themselves.
target_link_libraries(lspi_checked PUBLIC ${CMAKE_DL_LIBS})
add_executable(lspi_fmi_tests test_fmi_host.cpp $<TARGET_OBJECTS:lspi_allocation_counter>)
target_link_libraries(lspi_fmi_tests PRIVATE lspi_checked GTest::gtest GTest::gtest_main)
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
gtest_discover_tests(lspi_fmi_tests DISCOVERY_TIMEOUT 60)
