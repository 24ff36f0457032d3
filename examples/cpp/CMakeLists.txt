# A C++ controller that uses the installed lspi package:
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH=<lspi install prefix>
cmake_minimum_required(VERSION 3.20)
project(lspi_example LANGUAGES CXX)
find_package(lspi 0.1 REQUIRED)
add_executable(aolspi_example aolspi_example.cpp)
target_link_libraries(aolspi_example PRIVATE lspi::lspi)
# The README's 15-line example, kept compiling (tests/python/test_readme.py checks they are the same).
add_executable(minimal minimal.cpp)
target_link_libraries(minimal PRIVATE lspi::lspi)
# Kernel widths that set themselves: a population of widths learning together.
add_executable(width_population width_population.cpp)
target_link_libraries(width_population PRIVATE lspi::lspi)
# From Python to the controller: a policy saved in Python, run greedily on the pendulum FMU.
add_executable(deploy_policy deploy_policy.cpp)
target_link_libraries(deploy_policy PRIVATE lspi::lspi)
# The same policy file in C++ and in Python: bit-identical greedy actions and learning.
add_executable(policy_check policy_check.cpp)
target_link_libraries(policy_check PRIVATE lspi::lspi)
