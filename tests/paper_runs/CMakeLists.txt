# deploy/paper-runs.sh (the Bottleneck sweep across seeds) and its summary.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The summary's intervals come from srmt_fleet.stats (the C++ statistics), so it runs with the
# package's Python and this build's package.
add_test(NAME paper_summary
         COMMAND ${SRMT_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/summary_test.py
                 ${PROJECT_SOURCE_DIR}/deploy/paper_summary.py)
set_tests_properties(paper_summary PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "SRMT_BUILD_DIR=${CMAKE_BINARY_DIR}")
add_test(NAME paper_runs_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(paper_runs_resume PROPERTIES LABELS integration TIMEOUT 400)
