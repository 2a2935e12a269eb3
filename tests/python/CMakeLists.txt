# The Python package's pytest suites (Debian's python3-pytest), against the module in
# <build>/python: the environment (POGEMA's recorded episodes through the Python API, views
# of the batch env's buffers) and the policies (SRMT from Python against srmt_eval).
if(TARGET srmt_fleet_core)
  set(pytest_env "SRMT_PYTHON_DIR=${CMAKE_BINARY_DIR}/python" "SRMT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                 "SRMT_BUILD_DIR_ABS=${CMAKE_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME python_env
           COMMAND ${SRMT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_env.py ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_example.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_stats.py)
  set_tests_properties(python_env PROPERTIES LABELS unit ENVIRONMENT "${pytest_env}" TIMEOUT 300)
  add_test(NAME python_policies
           COMMAND ${SRMT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_policies.py)
  set_tests_properties(python_policies PROPERTIES LABELS integration ENVIRONMENT "${pytest_env}"
                       TIMEOUT 600)
endif()
