# The documents' commands against what is built: programs exist, their flags are known, the
# repository files they name exist (check_commands.py). Needs every program built (tests/run.sh
# builds all).
find_program(SRMT_PYTHON3 python3 REQUIRED)
add_test(NAME readme_commands
         COMMAND ${SRMT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_commands.py
                 --repo ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR} --doc README.md
                 --launcher deploy/launch-local.sh)
file(GLOB docs RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
add_test(NAME docs_commands
         COMMAND ${SRMT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_commands.py
                 --repo ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR} --allow-none
                 --doc ${docs})
set_tests_properties(readme_commands docs_commands PROPERTIES LABELS unit)
