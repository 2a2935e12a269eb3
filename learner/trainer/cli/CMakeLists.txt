# srmt_train: the in-process run, rollout-worker threads around the learner loop, and its
# end-of-run Bottleneck evaluation. A command: it joins the actor and the learner, which never
# link each other.
add_library(srmt_train_cli STATIC local_training.cpp bottleneck_eval.cpp)
target_include_directories(srmt_train_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_train_cli PUBLIC srmt_trainer srmt_actor_core srmt_policy_eval srmt_config
                      PRIVATE nlohmann_json::nlohmann_json fmt::fmt srmt_warnings)
add_executable(srmt_train main.cpp)
target_link_libraries(srmt_train PRIVATE srmt_train_cli srmt_learner_mpi srmt_config CLI11::CLI11
                      srmt_warnings)
