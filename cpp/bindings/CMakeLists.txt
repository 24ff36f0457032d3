# The private Python module lspi._core: thin bindings, one file per concept, no algorithm logic.
python_add_library(_core MODULE
  module.cpp
  in_use.cpp
  expose_basis.cpp
  expose_agents.cpp
  expose_learning.cpp
  expose_running.cpp
  expose_population.cpp
  expose_tasks.cpp
  expose_fmi.cpp
  expose_batch.cpp
  expose_vector_env.cpp
  expose_vector_tasks.cpp
  expose_vector_agents.cpp
  WITH_SOABI)
target_link_libraries(_core PRIVATE lspi::lspi pybind11::headers)
target_compile_definitions(_core PRIVATE LSPI_VERSION_INFO="${PROJECT_VERSION}")
install(TARGETS _core DESTINATION lspi COMPONENT python)
