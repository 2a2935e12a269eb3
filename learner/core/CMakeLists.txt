# Model-independent PPO learning core: GAE, returns normaliser, PPO loss, LR schedules, policy
# lag, minibatches, and their settings from the experiment config.
add_library(srmt_learner_core STATIC gae.cpp running_mean_std.cpp ppo_loss.cpp lr_scheduler.cpp
            policy_lag.cpp minibatches.cpp from_config.cpp)
target_include_directories(srmt_learner_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_core PUBLIC srmt_util srmt_config nlohmann_json::nlohmann_json
                      PRIVATE srmt_warnings)
