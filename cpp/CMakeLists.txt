# The C++ library lspi::lspi: headers in include/lspi, sources in src.
configure_file(include/lspi/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/lspi/version.hpp @ONLY)

add_library(lspi STATIC
  src/types.cpp
  src/memory_budget.cpp
  src/kernel.cpp
  src/compact_kernel.cpp
  src/neighbour_index.cpp
  src/recent_pairs.cpp
  src/sparse_td_system.cpp
  src/dictionary.cpp
  src/sparsification.cpp
  src/chebyshev.cpp
  src/chebyshev_actions.cpp
  src/action_space.cpp
  src/features.cpp
  src/solvers.cpp
  src/td_system.cpp
  src/exploration.cpp
  src/agents.cpp
  src/vector_actions.cpp
  src/vector_agents.cpp
  src/vector_learning.cpp
  src/gaussian_sum_argmax.cpp
  src/continuous_oklspi.cpp
  src/sparse_agents.cpp
  src/sparse_theta.cpp
  src/transition_dataset.cpp src/collect.cpp src/batch_learner.cpp src/batch_lspi.cpp src/batch_klspi.cpp
  src/interrupt.cpp
  src/learning.cpp
  src/population.cpp
  src/widths.cpp
  src/crc32.cpp
  src/agent_file.cpp
  src/vector_agent_file.cpp
  src/checkpoint.cpp
  src/action_noise.cpp
  src/safety.cpp
  src/deployed.cpp
  src/residual.cpp
  src/running.cpp
  src/task.cpp
  src/vector_environment.cpp
  src/declared_task.cpp
  src/cart_pole_task.cpp
  src/two_link_arm_task.cpp
  src/model_description.cpp
  src/fmu_library.cpp
  src/discrete_values.cpp
  src/real_bounds.cpp
  src/input_bounds.cpp
  src/fmi2_instance.cpp
  src/fmi_host.cpp
  src/fmi_vector_host.cpp
  src/fmi2_real_inputs.cpp
  src/fmi2_me_model.cpp
  src/fmi2_start_snapshots.cpp
  src/fmi2_me_run.cpp
  src/fmi2_me_host.cpp
  src/fmi2_me_vector_host.cpp
  src/me_solver.cpp
  src/me_rk4.cpp
  src/model_description_fmi3.cpp
  src/fmi3_instance.cpp
  src/fmi3_host.cpp
  src/fmi3_vector_host.cpp
)
add_library(lspi::lspi ALIAS lspi)
# The Model Exchange host's RK4 must round as the plants' C99 wrapper does: no fused multiply-add
# (-march=native offers FMA, and GCC contracts by default outside ISO C). tests/cpp sets the same
# for its copy of the sources.
set_source_files_properties(src/me_rk4.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_features(lspi PUBLIC cxx_std_17)
target_include_directories(lspi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lspi PUBLIC Eigen3::Eigen)
# dlopen/dlsym for the native FMU host (fmi_host.cpp). PRIVATE: for a static library CMake still
# passes it on to whatever links lspi, and nothing of it appears in the headers.
target_link_libraries(lspi PRIVATE ${CMAKE_DL_LIBS})
# CVODE for stiff Model Exchange FMUs (me_solver.hpp; found in the top-level CMakeLists.txt).
# PRIVATE, but a static library passes it on to what links lspi: the package config finds
# SUNDIALS again.
if(LSPI_WITH_CVODE)
  target_sources(lspi PRIVATE src/cvode_integrator.cpp)
  target_compile_definitions(lspi PRIVATE LSPI_WITH_CVODE)
  target_link_libraries(lspi PRIVATE SUNDIALS::cvode)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # -fopenmp-simd: honour the `omp simd` loops (no OpenMP runtime is used or linked).
  target_compile_options(lspi PRIVATE -Wall -Wextra -Wpedantic -fopenmp-simd)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives inside Eigen 3.4's vectorised kernels (uninitialised __m256d,
  # 16-byte stores into 8-byte tails); they are not in our code.
  target_compile_options(lspi PUBLIC
    "$<BUILD_INTERFACE:-Wno-maybe-uninitialized;-Wno-stringop-overflow;-Wno-stringop-overread>")
endif()
if(LSPI_NATIVE)
  target_compile_options(lspi PUBLIC -march=native)
endif()
set_target_properties(lspi PROPERTIES EXPORT_NAME lspi)

# The CMake package for C++ users (find_package(lspi) -> lspi::lspi), in the "development"
# component. The wheel takes only the "python" component (pyproject.toml), so the Python build's
# tree can install this package too: scripts/test.sh does, so that the C++ examples link the very
# objects the Python module was built from, and the library is compiled once for both.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS lspi EXPORT lspiTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/lspi DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT development FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/lspi/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lspi COMPONENT development)
install(EXPORT lspiTargets NAMESPACE lspi:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspi
  COMPONENT development)
configure_package_config_file(cmake/lspiConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lspiConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspi)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lspiConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lspiConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lspiConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspi COMPONENT development)
