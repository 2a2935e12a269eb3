# Model-independent PPO learning core: GAE, returns normaliser, PPO loss, LR schedules, policy
# lag, minibatches.
add_library(srmt_learner_core STATIC gae.cpp running_mean_std.cpp ppo_loss.cpp lr_scheduler.cpp
            policy_lag.cpp minibatches.cpp)
target_include_directories(srmt_learner_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_core PUBLIC srmt_util nlohmann_json::nlohmann_json
                      PRIVATE srmt_warnings)
