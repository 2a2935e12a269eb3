add_executable(test_env_map
  parsers_test.cpp
  benchmark_set_test.cpp
  generators_test.cpp
  map_graph_test.cpp
  distance_test.cpp
  task_check_test.cpp
)
target_link_libraries(test_env_map PRIVATE srmt_map GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_env_map PROPERTIES LABELS unit)
