add_executable(test_learner_core gae_test.cpp running_mean_std_test.cpp ppo_loss_test.cpp
               lr_scheduler_test.cpp policy_lag_test.cpp minibatches_test.cpp
               from_config_test.cpp ppo_bandit_test.cpp)
target_link_libraries(test_learner_core PRIVATE srmt_learner_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_learner_core PROPERTIES LABELS unit)

# PyTorch reference: the loss, its gradient, GAE and the normaliser against Sample Factory's
# formulas in torch (Debian's python3-torch, installed by tests/run.sh; fails if missing).
add_executable(learner_core_cmd learner_core_cmd.cpp)
target_link_libraries(learner_core_cmd PRIVATE srmt_learner_core nlohmann_json::nlohmann_json
                      srmt_warnings)
add_test(NAME learner_core_torch_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reference_test.py
                 --learner-core $<TARGET_FILE:learner_core_cmd>)
set_tests_properties(learner_core_torch_reference PROPERTIES LABELS reference TIMEOUT 300)
