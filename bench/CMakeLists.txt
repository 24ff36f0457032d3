# The C++ benchmark lspi_bench (issue #5); bench/run.py configures, builds and runs it.
# Built from the top level with -DLSPI_BUILD_BENCHMARKS=ON (and -DLSPI_BUILD_PLANTS=ON for the study
# run on the real FMU).
add_executable(lspi_bench lspi_bench.cpp)
target_link_libraries(lspi_bench PRIVATE lspi::lspi)
target_compile_features(lspi_bench PRIVATE cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_bench PRIVATE -Wall -Wextra)
endif()
# Record the flags the benchmark (and the library) were compiled with in its JSON output.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _lspi_bench_config)
set(_lspi_bench_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_lspi_bench_config}}")
if(LSPI_NATIVE)
  string(APPEND _lspi_bench_flags " -march=native")
endif()
string(STRIP "${_lspi_bench_flags}" _lspi_bench_flags)
target_compile_definitions(lspi_bench PRIVATE
  "LSPI_BENCH_CXX_FLAGS=\"${_lspi_bench_flags} (${CMAKE_BUILD_TYPE})\"")

# The pendulum FMU for the study run: when the plants are built (plants/CMakeLists.txt defines
# lspi_fmu_dc_motor_pendulum only if it found the FMI headers), extract the packed .fmu into the
# build tree, as a user would, and tell lspi_bench where it is. Without it lspi_bench falls back to
# the C++ model (bench/pendulum_model.hpp) and says so.
if(TARGET lspi_fmu_dc_motor_pendulum)
  get_target_property(_lspi_bench_plants_dir lspi_fmu_dc_motor_pendulum BINARY_DIR)
  set(_lspi_bench_fmu ${_lspi_bench_plants_dir}/dc_motor_pendulum.fmu)
  set(_lspi_bench_fmu_dir ${CMAKE_CURRENT_BINARY_DIR}/fmus/dc_motor_pendulum)
  add_custom_command(
    OUTPUT ${_lspi_bench_fmu_dir}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_lspi_bench_fmu_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_lspi_bench_fmu_dir}
    COMMAND ${CMAKE_COMMAND} -E chdir ${_lspi_bench_fmu_dir} ${CMAKE_COMMAND} -E tar xf ${_lspi_bench_fmu}
    COMMAND ${CMAKE_COMMAND} -E touch ${_lspi_bench_fmu_dir}/modelDescription.xml
    DEPENDS ${_lspi_bench_fmu} lspi_fmu_dc_motor_pendulum
    COMMENT "Extracting dc_motor_pendulum.fmu for lspi_bench"
    VERBATIM)
  add_custom_target(lspi_bench_fmu DEPENDS ${_lspi_bench_fmu_dir}/modelDescription.xml)
  add_dependencies(lspi_bench lspi_bench_fmu)
  target_compile_definitions(lspi_bench PRIVATE "LSPI_BENCH_FMU_DIR=\"${_lspi_bench_fmu_dir}\"")
endif()
