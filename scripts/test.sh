#!/usr/bin/env bash
# Sets up (scripts/setup.sh) and runs every test: the C++ tests (ctest), a C++ consumer of the
# installed CMake package, and the Python tests (pytest). Exits non-zero on any failure, and on any
# skipped test: setup.sh installs every optional dependency, so here a skip means that something
# was not built or installed (LSPI_FAIL_ON_SKIP, read by tests/cpp/test_main.cpp and tests/conftest.py;
# a plain `ctest` or `pytest` still just reports skips).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export LSPI_FAIL_ON_SKIP=1

jobs=$(nproc 2>/dev/null || echo 2)
# The time of each phase, so that a slow CI run shows where its minutes went.
phase() { echo "== scripts/test.sh at ${SECONDS}s: $*"; }
phase "setup done"
prefix="$PWD/build/cpp-install"
# The CMake package from setup.sh's Python build tree (build/python: -O3 -march=native): the C++
# examples and deploy_check link the very objects the Python module was built from, and the
# library is not compiled again for them. Its C++ tests run once, below, in the sanitized portable
# build; the Python tests run on this native -O3 build (the bit-for-bit FMU trajectories included).
cmake --install build/python --component development --prefix "$prefix" >/dev/null

# The installed CMake package works for a C++ user: build and run the example against it.
cmake -S examples/cpp -B build/cpp-example -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build build/cpp-example
./build/cpp-example/aolspi_example
./build/cpp-example/minimal
./build/cpp-example/width_population
# A policy learnt in Python, run by C++ on the FMU: the same score (37) (issue 11).
python3 examples/python/deploy_check.py build/cpp-example

phase "native examples done"
# The portable build a controller vendor ships (LSPI_NATIVE=OFF: no -march=native), built with
# AddressSanitizer and UndefinedBehaviorSanitizer (issue 15; one build serves both, so CI stays
# well inside its time): the C++ tests, the FMI hosts and the plants' C included, and the example
# programs built against its installed package, pass, and any memory error or undefined
# behaviour stops them.
portable="$PWD/build/cpp-portable-install"
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# -O1: the sanitizers' usual level, and quicker to build than -O3 (the whole CI: 10 min 36 s against 11 min 50 s).
cmake -S . -B build/cpp-portable -G Ninja -DCMAKE_BUILD_TYPE=Release -DLSPI_BUILD_TESTS=ON -DLSPI_NATIVE=OFF \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$sanitize" -DCMAKE_C_FLAGS="$sanitize" -DCMAKE_EXE_LINKER_FLAGS="$sanitize" \
  -DCMAKE_INSTALL_PREFIX="$portable" >/dev/null
cmake --build build/cpp-portable -j "$jobs"
phase "sanitized build done"
ctest --test-dir build/cpp-portable --output-on-failure -j "$jobs"
cmake --install build/cpp-portable >/dev/null
cmake -S examples/cpp -B build/cpp-portable-example -G Ninja -DCMAKE_PREFIX_PATH="$portable" \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DCMAKE_CXX_FLAGS="$sanitize" -DCMAKE_EXE_LINKER_FLAGS="$sanitize" >/dev/null
cmake --build build/cpp-portable-example --target aolspi_example width_population
./build/cpp-portable-example/aolspi_example
./build/cpp-portable-example/width_population
unset ASAN_OPTIONS UBSAN_OPTIONS
phase "sanitized tests and examples done"

# The Python package is typed (py.typed, _core.pyi): check it.
python3 -m mypy --ignore-missing-imports python/lspi

# pytest exits 5 when it collects nothing: that is a failure here too (set -e).
python3 -m pytest tests -q -p no:cacheprovider
phase "all passed"
