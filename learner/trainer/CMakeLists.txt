# The PPO learner over trajectory chunks, the in-process training loop, and srmt_train.
add_library(srmt_learner STATIC ppo_learner.cpp learner_loop.cpp local_training.cpp bottleneck_eval.cpp
            training_checkpoint.cpp behaviour_cloning.cpp)
target_include_directories(srmt_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner PUBLIC srmt_learner_core srmt_actor srmt_rollout srmt_model
                      srmt_config srmt_eval srmt_policy_eval srmt_checkpoint PRIVATE nlohmann_json::nlohmann_json fmt::fmt srmt_warnings)
add_executable(srmt_train main.cpp)
target_link_libraries(srmt_train PRIVATE srmt_learner srmt_config CLI11::CLI11 srmt_warnings)
add_executable(srmt_bc bc_main.cpp)
target_link_libraries(srmt_bc PRIVATE srmt_learner srmt_config CLI11::CLI11 srmt_warnings)
