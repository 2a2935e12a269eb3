# Tests of actor/: the rollout worker, the SRMT evaluation policy, and srmt_eval's library (eval/).
add_executable(test_actor rollout_worker_test.cpp srmt_policy_test.cpp)
target_link_libraries(test_actor PRIVATE srmt_actor_core srmt_config GTest::gtest_main srmt_warnings)
target_compile_definitions(test_actor PRIVATE SRMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_actor PROPERTIES LABELS unit)

add_executable(test_policy_eval policy_eval_test.cpp)
target_link_libraries(test_policy_eval PRIVATE srmt_policy_eval GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_policy_eval PROPERTIES LABELS unit)
