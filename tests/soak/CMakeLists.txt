# One hour of the local fleet with every process's resident memory recorded (label slow; not
# in CI): ctest -L soak, or tests/soak/soak_fleet.sh BUILD_DIR [--seconds S].
add_test(NAME soak_fleet_1h COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/soak_fleet.sh ${CMAKE_BINARY_DIR})
set_tests_properties(soak_fleet_1h PROPERTIES LABELS "slow;soak" TIMEOUT 4000 RUN_SERIAL TRUE)
