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
# The result tables the documents quote against the committed result files (check_figures.py);
# deploy/paper_summary.py needs this build's srmt_fleet, hence the package's Python.
add_test(NAME docs_figures
         COMMAND ${SRMT_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py
                 --repo ${PROJECT_SOURCE_DIR} --python ${SRMT_PYTHON_EXECUTABLE}
                 --doc README.md docs/lmapf.md docs/paper-runs.md docs/training.md)
set_tests_properties(docs_figures PROPERTIES LABELS unit
                     ENVIRONMENT "SRMT_BUILD_DIR=${CMAKE_BINARY_DIR}")
add_test(NAME docs_figures_checker
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_figures_test.sh ${SRMT_PYTHON_EXECUTABLE}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_figures_checker PROPERTIES LABELS unit)
add_test(NAME docs_commands_checker
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_commands_test.sh ${SRMT_PYTHON3}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs_commands_checker PROPERTIES LABELS unit)
