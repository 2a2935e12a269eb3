# srmt_monitor: the fleet view and curve plots (unit); a real learner + actor + monitor over
# loopback, the actor SIGKILLed and shown dead within 2 s (integration).
add_executable(test_monitor_unit monitor_unit_test.cpp)
target_link_libraries(test_monitor_unit PRIVATE srmt_monitor_view GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_monitor_unit PROPERTIES LABELS unit)

find_program(SRMT_FASTDDS_TOOL fastdds)
add_executable(test_monitor monitor_test.cpp)
target_link_libraries(test_monitor PRIVATE srmt_test_child_process nlohmann_json::nlohmann_json
                      GTest::gtest_main srmt_warnings)
add_dependencies(test_monitor srmt_learner_cmd srmt_actor_cmd srmt_monitor)
target_compile_definitions(test_monitor PRIVATE
  SRMT_LEARNER_BIN="$<TARGET_FILE:srmt_learner_cmd>"
  SRMT_ACTOR_BIN="$<TARGET_FILE:srmt_actor_cmd>"
  SRMT_MONITOR_BIN="$<TARGET_FILE:srmt_monitor>"
  SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs"
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}"
  $<$<BOOL:${SRMT_FASTDDS_TOOL}>:SRMT_FASTDDS_TOOL="${SRMT_FASTDDS_TOOL}">)
gtest_discover_tests(test_monitor PROPERTIES LABELS integration TIMEOUT 300
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
