# Careless and hostile input to the commands (issue "hostile input"): bad flags and values.
add_test(NAME hostile_bad_flags
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_flags.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_bad_flags PROPERTIES LABELS unit TIMEOUT 60)
