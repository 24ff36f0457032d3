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

# The native FMU host (fmi_host.cpp) in its own executable: it needs the plant FMUs, extracted into the build tree here so that the tests read the packed .fmu
# exactly as a user would. Without the plants (no FMI headers at configure time) the FMU tests
# skip themselves.
target_link_libraries(lspi_checked PUBLIC ${CMAKE_DL_LIBS})
add_executable(lspi_fmi_tests test_fmi_host.cpp $<TARGET_OBJECTS:lspi_allocation_counter>)
target_link_libraries(lspi_fmi_tests PRIVATE lspi_checked GTest::gtest GTest::gtest_main)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_fmi_tests PRIVATE -Wall -Wextra)
endif()
if(TARGET lspi_fmus)
  get_target_property(_lspi_plants_dir lspi_fmus BINARY_DIR)
  set(_lspi_test_fmus ${CMAKE_CURRENT_BINARY_DIR}/fmus)
  set(_lspi_test_fmu_files "")
  foreach(_name IN ITEMS dc_motor_pendulum car_on_hill)
    set(_fmu ${_lspi_plants_dir}/${_name}.fmu)
    set(_out ${_lspi_test_fmus}/${_name})
    add_custom_command(
      OUTPUT ${_out}/modelDescription.xml
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${_out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
      COMMAND ${CMAKE_COMMAND} -E chdir ${_out} ${CMAKE_COMMAND} -E tar xf ${_fmu}
      COMMAND ${CMAKE_COMMAND} -E touch ${_out}/modelDescription.xml
      DEPENDS ${_fmu} lspi_fmus
      COMMENT "Extracting ${_name}.fmu for the FMU host tests"
      VERBATIM)
    list(APPEND _lspi_test_fmu_files ${_out}/modelDescription.xml)
  endforeach()
  add_custom_target(lspi_test_fmus DEPENDS ${_lspi_test_fmu_files})
  add_dependencies(lspi_fmi_tests lspi_test_fmus)
  target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_FMU_DIR="${_lspi_test_fmus}")
endif()
# A shared library that exports fmi2GetVersion and nothing else of FMI: the host must say which
# function is missing.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/not_an_fmu.c
     "const char* fmi2GetVersion(void) { return \"2.0\"; }\n")
add_library(lspi_test_not_an_fmu MODULE ${CMAKE_CURRENT_BINARY_DIR}/not_an_fmu.c)
add_dependencies(lspi_fmi_tests lspi_test_not_an_fmu)
target_compile_definitions(lspi_fmi_tests PRIVATE LSPI_TEST_NOT_AN_FMU="$<TARGET_FILE:lspi_test_not_an_fmu>")
gtest_discover_tests(lspi_fmi_tests DISCOVERY_TIMEOUT 60)
