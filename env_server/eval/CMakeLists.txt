# Evaluating policies over instance sets and seeds: metrics with 95% confidence intervals
# (library srmt_env_eval).
add_library(srmt_env_eval STATIC stats.cpp evaluation.cpp eval_sets.cpp throughput.cpp)
target_include_directories(srmt_env_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_env_eval PUBLIC srmt_env_core fmt::fmt Threads::Threads PRIVATE
                      nlohmann_json::nlohmann_json srmt_warnings)
