# The actor-learner contract (common/rollout): the in-process seam.
add_executable(test_rollout seam_test.cpp)
target_link_libraries(test_rollout PRIVATE srmt_rollout GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_rollout PROPERTIES LABELS unit)
