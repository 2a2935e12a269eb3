# The Python package srmt_fleet: the C++ core bound with pybind11 (Debian's pybind11-dev) for
# Debian's python3 with numpy, and its Python layer, laid out in <build>/python/srmt_fleet so
# that `PYTHONPATH=<build>/python python3 -c "import srmt_fleet"` works after the build. It
# sits above actor/ and env_server/ (the SRMT policy, the environment, the LMAPF suite) and
# links no learner library.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with python3-numpy (not a pyenv shim)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(SRMT_PYTHON_DIR "${CMAKE_BINARY_DIR}/python" CACHE INTERNAL "")
set(SRMT_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" CACHE INTERNAL "")
pybind11_add_module(srmt_fleet_core MODULE srmt_fleet/_core.cpp)
set_target_properties(srmt_fleet_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY "${SRMT_PYTHON_DIR}/srmt_fleet")
target_link_libraries(srmt_fleet_core PRIVATE srmt_policy_eval srmt_actor_core srmt_env_core
                      srmt_env_eval srmt_benchmark srmt_model_core srmt_util)

file(GLOB SRMT_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/srmt_fleet/*.py")
set(copied "")
foreach(src ${SRMT_PYTHON_SOURCES})
  get_filename_component(name "${src}" NAME)
  set(dst "${SRMT_PYTHON_DIR}/srmt_fleet/${name}")
  add_custom_command(OUTPUT "${dst}" COMMAND ${CMAKE_COMMAND} -E copy "${src}" "${dst}"
                     DEPENDS "${src}" COMMENT "srmt_fleet/${name}")
  list(APPEND copied "${dst}")
endforeach()
add_custom_target(srmt_fleet_python ALL DEPENDS ${copied})
add_dependencies(srmt_fleet_core srmt_fleet_python)
