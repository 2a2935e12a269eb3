add_executable(test_env
  collision_test.cpp
  observation_test.cpp
  environment_test.cpp
  reward_test.cpp
  config_test.cpp
  pool_test.cpp
)
target_link_libraries(test_env PRIVATE srmt_env_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_env PROPERTIES LABELS unit)
