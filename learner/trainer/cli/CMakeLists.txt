# srmt_train: the in-process run. A command: it joins the actor's rollout workers
# (actor::LocalActorsFor) and end-of-run Bottleneck evaluation to the learner's in-process
# trainer (learner/trainer/local_training.hpp), libraries that never link each other.
add_executable(srmt_train main.cpp)
target_link_libraries(srmt_train PRIVATE srmt_trainer srmt_actor_core srmt_policy_eval
                      srmt_learner_mpi srmt_config CLI11::CLI11 nlohmann_json::nlohmann_json
                      fmt::fmt srmt_warnings)
