# The PPO learner over trajectory chunks, the learner loop (any ChunkSource), the in-process
# trainer (on rollout::LocalActors, which the program supplies), its checkpoints, behaviour
# cloning (library srmt_trainer) and srmt_bc.
add_library(srmt_trainer STATIC ppo_learner.cpp data_parallel.cpp learner_loop.cpp run_folder.cpp training_checkpoint.cpp
            behaviour_cloning.cpp local_training.cpp)
target_include_directories(srmt_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_trainer PUBLIC srmt_learner_core srmt_rollout srmt_model_core srmt_config
                      srmt_env_core srmt_checkpoint srmt_render
                      PRIVATE nlohmann_json::nlohmann_json fmt::fmt srmt_warnings)
add_executable(srmt_bc bc_main.cpp)
target_link_libraries(srmt_bc PRIVATE srmt_trainer srmt_config CLI11::CLI11 srmt_warnings)
add_subdirectory(cli)
