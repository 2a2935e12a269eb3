add_executable(test_learner_core gae_test.cpp running_mean_std_test.cpp ppo_loss_test.cpp
               lr_scheduler_test.cpp policy_lag_test.cpp minibatches_test.cpp
               from_config_test.cpp ppo_bandit_test.cpp)
target_link_libraries(test_learner_core PRIVATE srmt_learner_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_learner_core PROPERTIES LABELS unit)
