# lspi plants: FMI 2.0 co-simulation FMUs built from one shared wrapper (common/) and one
# model.c + modelDescription.xml per plant; test FMUs (tests/fmus), among them Model Exchange ones
# built with common/fmi2_me.c and FMI 3.0 ones with common/fmi3_cosim.c.
#
# Standalone:       cmake -S plants -B /tmp/pb && cmake --build /tmp/pb
# From a parent:    add_subdirectory(plants)   (after find_package(Python COMPONENTS Interpreter ...))
#
# Results: <build>/<name>.fmu for every plant, target `lspi_fmus` builds them all, and
# install(FILES ...) puts them into ${LSPI_PLANTS_INSTALL_DIR} (default lspi/plants/fmus,
# relative to the wheel's platlib root under scikit-build-core), install component
# ${LSPI_PLANTS_INSTALL_COMPONENT} (default "python", the one pyproject.toml installs).
#
# The FMI 2.0 headers come from the installed fmpy (<fmpy>/c-code), found with the Python
# interpreter CMake found, or from the cache variable LSPI_FMI_HEADERS_DIR. Without either, the
# plants are skipped with a warning.

cmake_minimum_required(VERSION 3.18)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(lspi_plants LANGUAGES C)
  set(_lspi_plants_standalone TRUE)
else()
  enable_language(C)
  set(_lspi_plants_standalone FALSE)
endif()

set(LSPI_FMI_HEADERS_DIR "" CACHE PATH
    "Directory holding fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h (empty: ask fmpy)")
set(LSPI_PLANTS_INSTALL_DIR "lspi/plants/fmus" CACHE STRING
    "Install destination of the .fmu files")
set(LSPI_PLANTS_INSTALL_COMPONENT "python" CACHE STRING
    "Install component of the .fmu files (pyproject.toml installs the 'python' component)")

# --- FMI headers -----------------------------------------------------------------------------
set(_lspi_fmi_dir "${LSPI_FMI_HEADERS_DIR}")
if(NOT _lspi_fmi_dir)
  if(NOT Python_EXECUTABLE AND NOT Python3_EXECUTABLE)
    find_package(Python COMPONENTS Interpreter QUIET)
  endif()
  if(Python_EXECUTABLE)
    set(_lspi_python "${Python_EXECUTABLE}")
  elseif(Python3_EXECUTABLE)
    set(_lspi_python "${Python3_EXECUTABLE}")
  endif()
  if(_lspi_python)
    execute_process(
      COMMAND "${_lspi_python}" -c
              "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"
      OUTPUT_VARIABLE _lspi_fmi_dir
      OUTPUT_STRIP_TRAILING_WHITESPACE
      ERROR_QUIET
      RESULT_VARIABLE _lspi_fmpy_rc)
    if(NOT _lspi_fmpy_rc EQUAL 0)
      set(_lspi_fmi_dir "")
    endif()
  endif()
endif()

if(NOT _lspi_fmi_dir OR NOT EXISTS "${_lspi_fmi_dir}/fmi2Functions.h"
   OR NOT EXISTS "${_lspi_fmi_dir}/fmi2FunctionTypes.h"
   OR NOT EXISTS "${_lspi_fmi_dir}/fmi2TypesPlatform.h")
  message(WARNING
    "lspi plants: FMI 2.0 headers not found (looked in '${_lspi_fmi_dir}'). Install fmpy for the "
    "Python interpreter CMake uses, or set LSPI_FMI_HEADERS_DIR. The plant FMUs are skipped.")
  if(NOT TARGET lspi_fmus)
    add_custom_target(lspi_fmus
      COMMAND "${CMAKE_COMMAND}" -E echo "lspi plants skipped: FMI 2.0 headers not found at configure time")
  endif()
  return()
endif()
message(STATUS "lspi plants: FMI 2.0 headers from ${_lspi_fmi_dir}")

# --- platform folder inside the FMU (FMI 2.0 section 2.3) ------------------------------------
if(CMAKE_SIZEOF_VOID_P EQUAL 8)
  set(_lspi_bits 64)
else()
  set(_lspi_bits 32)
endif()
if(WIN32)
  set(_lspi_platform "win${_lspi_bits}")
  set(_lspi_suffix ".dll")
elseif(APPLE)
  set(_lspi_platform "darwin${_lspi_bits}")
  set(_lspi_suffix ".dylib")
else()
  set(_lspi_platform "linux${_lspi_bits}")
  set(_lspi_suffix ".so")
endif()

# FMI 3.0 names the folder by a platform tuple <arch>-<os> (FMI 3.0 section 2.5.1.4).
string(TOLOWER "${CMAKE_SYSTEM_PROCESSOR}" _lspi_arch)
if(_lspi_arch MATCHES "^(x86_64|amd64)$")
  set(_lspi_arch x86_64)
elseif(_lspi_arch MATCHES "^(aarch64|arm64)$")
  set(_lspi_arch aarch64)
elseif(_lspi_arch MATCHES "^i.86$")
  set(_lspi_arch x86)
endif()
if(WIN32)
  set(_lspi_platform3 "${_lspi_arch}-windows")
elseif(APPLE)
  set(_lspi_platform3 "${_lspi_arch}-darwin")
else()
  set(_lspi_platform3 "${_lspi_arch}-linux")
endif()

# --- one FMU per plant ----------------------------------------------------------------------
set(LSPI_PLANT_NAMES dc_motor_pendulum car_on_hill cart_pole two_link_arm)
# Test FMUs (tests/fmus/<name>): the same wrapper and equations in the export styles of other
# tools, for the hosts' tests; built beside the plants, never installed.
set(_lspi_test_fmu_dir "${CMAKE_CURRENT_SOURCE_DIR}/../tests/fmus")
set(LSPI_TEST_FMU_NAMES "")
# Model Exchange test FMUs are linked with fmi2_me.c instead of fmi2_cosim.c; the FMI 3.0 ones with
# the FMI 3.0 wrapper (common/fmi3_cosim.c).
set(_lspi_me_test_fmus pendulum_me car_me pendulum_stiff_me ramp_me arm_me)
set(_lspi_fmi3_fmus pendulum_fmi3 pendulum_fmi3_integer_input pendulum_fmi3_switch arm_fmi3)
foreach(_test_fmu pendulum_start_values pendulum_free pendulum_fmu_state pendulum_integer_input pendulum_switch
        ${_lspi_me_test_fmus} ${_lspi_fmi3_fmus})
  if(EXISTS "${_lspi_test_fmu_dir}/${_test_fmu}/model.c")
    list(APPEND LSPI_TEST_FMU_NAMES ${_test_fmu})
  endif()
endforeach()
set(_lspi_fmu_files "")
set(_lspi_fmu_targets "")

foreach(_name IN LISTS LSPI_PLANT_NAMES LSPI_TEST_FMU_NAMES)
  set(_lib lspi_plant_${_name})
  if(_name IN_LIST LSPI_PLANT_NAMES)
    set(_src "${CMAKE_CURRENT_SOURCE_DIR}/${_name}")
  else()
    set(_src "${_lspi_test_fmu_dir}/${_name}")
  endif()
  set(_stage "${CMAKE_CURRENT_BINARY_DIR}/fmu_stage/${_name}")
  if(_name IN_LIST _lspi_fmi3_fmus)
    set(_wrapper fmi3_cosim.c plant_wrapper.h)
    set(_platform_dir "${_lspi_platform3}")
  elseif(_name IN_LIST _lspi_me_test_fmus)
    set(_wrapper fmi2_me.c fmi2_common.h fmi2_fmu_state.h plant_wrapper.h plant_model_me.h)
    set(_platform_dir "${_lspi_platform}")
  else()
    set(_wrapper fmi2_cosim.c fmi2_common.h fmi2_fmu_state.h plant_wrapper.h)
    set(_platform_dir "${_lspi_platform}")
  endif()
  list(TRANSFORM _wrapper PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/common/")
  set(_binary "binaries/${_platform_dir}/${_name}${_lspi_suffix}")
  set(_fmu "${CMAKE_CURRENT_BINARY_DIR}/${_name}.fmu")

  add_library(${_lib} MODULE
    ${_wrapper}
    "${CMAKE_CURRENT_SOURCE_DIR}/common/plant_model.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/common/plant_integrate.h"
    "${_src}/model.c")
  set_target_properties(${_lib} PROPERTIES
    OUTPUT_NAME "${_name}"          # the modelIdentifier
    PREFIX ""
    SUFFIX "${_lspi_suffix}"
    C_STANDARD 99
    C_STANDARD_REQUIRED ON
    C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden      # only the FMI2_Export (fmi2*) functions stay visible
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${_lib} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/common"
                             "${CMAKE_CURRENT_SOURCE_DIR}/dc_motor_pendulum"   # pendulum_equations.h
                             "${CMAKE_CURRENT_SOURCE_DIR}/car_on_hill"         # car_equations.h
                             "${CMAKE_CURRENT_SOURCE_DIR}/two_link_arm")       # arm_model.h
  # SYSTEM: fmi3FunctionTypes.h declares two callbacks without a prototype (-Wstrict-prototypes).
  target_include_directories(${_lib} SYSTEM PRIVATE "${_lspi_fmi_dir}")
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${_lib} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wstrict-prototypes
                                           $<$<CONFIG:>:-O2>)
    if(NOT APPLE)
      target_link_options(${_lib} PRIVATE "LINKER:--no-undefined")
    endif()
  elseif(MSVC)
    target_compile_options(${_lib} PRIVATE /W4 $<$<CONFIG:>:/O2>)
  endif()
  if(UNIX)
    target_link_libraries(${_lib} PRIVATE m)
  endif()

  add_custom_command(
    OUTPUT "${_fmu}"
    COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_stage}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${_stage}/binaries/${_platform_dir}"
    COMMAND "${CMAKE_COMMAND}" -E copy "${_src}/modelDescription.xml" "${_stage}/modelDescription.xml"
    COMMAND "${CMAKE_COMMAND}" -E copy "$<TARGET_FILE:${_lib}>" "${_stage}/${_binary}"
    COMMAND "${CMAKE_COMMAND}" -E rm -f "${_fmu}"
    COMMAND "${CMAKE_COMMAND}" -E chdir "${_stage}"
            "${CMAKE_COMMAND}" -E tar cf "${_fmu}" --format=zip "--mtime=1980-01-02 00:00:00 UTC"
            modelDescription.xml "${_binary}"
    DEPENDS ${_lib} "${_src}/modelDescription.xml"
    COMMENT "Packing ${_name}.fmu"
    VERBATIM)
  add_custom_target(lspi_fmu_${_name} ALL DEPENDS "${_fmu}")

  if(_name IN_LIST LSPI_PLANT_NAMES)
    list(APPEND _lspi_fmu_files "${_fmu}")  # installed; the test FMUs are not
  endif()
  list(APPEND _lspi_fmu_targets lspi_fmu_${_name})
endforeach()

add_custom_target(lspi_fmus DEPENDS ${_lspi_fmu_targets})

# The packed FMUs extracted again in the build tree, exactly as a user (or fmpy) would, for the C++
# FMU host's tests and benchmarks: LSPI_EXTRACTED_FMU_DIR/<name>/modelDescription.xml.
set(LSPI_EXTRACTED_FMU_DIR "${CMAKE_CURRENT_BINARY_DIR}/extracted" CACHE INTERNAL "extracted plant FMUs")
set(_lspi_extracted_files "")
foreach(_name IN LISTS LSPI_PLANT_NAMES LSPI_TEST_FMU_NAMES)
  set(_out "${LSPI_EXTRACTED_FMU_DIR}/${_name}")
  add_custom_command(
    OUTPUT "${_out}/modelDescription.xml"
    COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_out}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${_out}"
    COMMAND "${CMAKE_COMMAND}" -E chdir "${_out}" "${CMAKE_COMMAND}" -E tar xf "${CMAKE_CURRENT_BINARY_DIR}/${_name}.fmu"
    COMMAND "${CMAKE_COMMAND}" -E touch "${_out}/modelDescription.xml"
    DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/${_name}.fmu" lspi_fmu_${_name}
    COMMENT "Extracting ${_name}.fmu"
    VERBATIM)
  list(APPEND _lspi_extracted_files "${_out}/modelDescription.xml")
endforeach()
add_custom_target(lspi_extracted_fmus DEPENDS ${_lspi_extracted_files})

install(FILES ${_lspi_fmu_files}
        DESTINATION "${LSPI_PLANTS_INSTALL_DIR}"
        COMPONENT "${LSPI_PLANTS_INSTALL_COMPONENT}")
# The FMI wrapper's sources, for lspi.export.export_fmu (a controller FMU is built from them and
# the exported policy at export time, with the same state machine and argument checks).
install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/common/fmi2_cosim.c" "${CMAKE_CURRENT_SOURCE_DIR}/common/fmi2_common.h"
              "${CMAKE_CURRENT_SOURCE_DIR}/common/plant_wrapper.h"
              "${CMAKE_CURRENT_SOURCE_DIR}/common/fmi2_fmu_state.h"
              "${CMAKE_CURRENT_SOURCE_DIR}/common/plant_model.h"
              "${CMAKE_CURRENT_SOURCE_DIR}/common/plant_integrate.h"
        DESTINATION "lspi/export/fmi2" COMPONENT "${LSPI_PLANTS_INSTALL_COMPONENT}")

# --- checks: `fmpy validate` on each FMU (exit status = number of problems) -------------------
if(_lspi_python AND (_lspi_plants_standalone OR BUILD_TESTING OR LSPI_BUILD_TESTS))
  enable_testing()
  foreach(_name IN LISTS LSPI_PLANT_NAMES _lspi_me_test_fmus _lspi_fmi3_fmus
                  ITEMS pendulum_fmu_state pendulum_integer_input pendulum_switch)
    add_test(NAME plants.validate.${_name}
             COMMAND "${_lspi_python}" -m fmpy.cli validate "${CMAKE_CURRENT_BINARY_DIR}/${_name}.fmu")
  endforeach()
endif()
