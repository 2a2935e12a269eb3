add_executable(test_env
  collision_test.cpp
  observation_test.cpp
  environment_test.cpp
  reward_test.cpp
  config_test.cpp
  pool_test.cpp
  pibt_test.cpp
  follower_planner_test.cpp
  episodes_test.cpp
  benchmark_episodes_test.cpp
)
target_link_libraries(test_env PRIVATE srmt_env_core GTest::gtest_main srmt_warnings)
target_compile_definitions(test_env PRIVATE SRMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_env PROPERTIES LABELS unit)

# The replay command end to end (needs the srmt_env executable).
if(TARGET srmt_env)
  add_executable(test_env_replay replay_test.cpp)
  target_link_libraries(test_env_replay PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
    srmt_warnings)
  target_compile_definitions(test_env_replay PRIVATE SRMT_ENV_BIN="$<TARGET_FILE:srmt_env>")
  add_dependencies(test_env_replay srmt_env)
  gtest_discover_tests(test_env_replay PROPERTIES LABELS integration)
endif()
