# Decentralised execution: one agent's inference against the centralised batch (unit), and
# srmt_eval --decentralised with real srmt_agent processes against the centralised evaluation
# (integration).
add_executable(test_srmt_agent srmt_agent_test.cpp)
target_link_libraries(test_srmt_agent PRIVATE srmt_agent_lib GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_srmt_agent PROPERTIES LABELS unit)

add_executable(test_decentralised decentralised_eval_test.cpp)
target_link_libraries(test_decentralised PRIVATE srmt_decentralised_eval srmt_actor_core fmt::fmt
                      GTest::gtest_main srmt_warnings)
target_compile_definitions(test_decentralised PRIVATE
  SRMT_AGENT_BINARY="$<TARGET_FILE:srmt_agent>"
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}")
add_dependencies(test_decentralised srmt_agent)
gtest_discover_tests(test_decentralised PROPERTIES LABELS integration TIMEOUT 300
                     DISCOVERY_TIMEOUT 60)

add_executable(test_decentralised_resend resend_test.cpp)
target_link_libraries(test_decentralised_resend PRIVATE srmt_agent_lib srmt_env_dds fmt::fmt
                      nlohmann_json::nlohmann_json GTest::gtest_main srmt_warnings)
target_compile_definitions(test_decentralised_resend PRIVATE
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}")
gtest_discover_tests(test_decentralised_resend PROPERTIES LABELS integration TIMEOUT 120
                     DISCOVERY_TIMEOUT 60)
