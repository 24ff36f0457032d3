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
# lspi_extracted_fmus only if it found the FMI headers, and extracts the packed .fmu there as a
# user would), tell lspi_bench where it is. Without it lspi_bench falls back to
# the C++ model (bench/pendulum_model.hpp) and says so.
if(TARGET lspi_extracted_fmus)
  add_dependencies(lspi_bench lspi_extracted_fmus)
  target_compile_definitions(lspi_bench PRIVATE "LSPI_BENCH_FMU_DIR=\"${LSPI_EXTRACTED_FMU_DIR}/dc_motor_pendulum\"")
endif()

# The greedy step over vector actions (bench/action_argmax.py builds and runs it).
add_executable(lspi_action_argmax action_argmax.cpp)
target_link_libraries(lspi_action_argmax PRIVATE lspi::lspi)
target_compile_features(lspi_action_argmax PRIVATE cxx_std_17)

# The local (sparse) learning step of issue 13; bench/sparse.py builds and runs it.
add_executable(lspi_sparse_bench sparse_bench.cpp)
target_link_libraries(lspi_sparse_bench PRIVATE lspi::lspi)
target_compile_features(lspi_sparse_bench PRIVATE cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lspi_sparse_bench PRIVATE -Wall -Wextra)
endif()
target_compile_definitions(lspi_sparse_bench PRIVATE
  "LSPI_BENCH_CXX_FLAGS=\"${_lspi_bench_flags} (${CMAKE_BUILD_TYPE})\"")

# The vector-action agents' greedy action and learning step (issue 14); bench/vector_agents.py
# builds and runs it.
add_executable(lspi_vector_agents_bench vector_agents_bench.cpp)
target_link_libraries(lspi_vector_agents_bench PRIVATE lspi::lspi)
target_compile_features(lspi_vector_agents_bench PRIVATE cxx_std_17)
target_compile_definitions(lspi_vector_agents_bench PRIVATE
  "LSPI_BENCH_CXX_FLAGS=\"${_lspi_bench_flags} (${CMAKE_BUILD_TYPE})\"")
