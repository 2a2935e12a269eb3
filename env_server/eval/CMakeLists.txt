# Evaluating policies over instance sets and seeds: metrics with 95% confidence intervals.
add_library(srmt_eval STATIC stats.cpp evaluation.cpp eval_sets.cpp throughput.cpp)
target_include_directories(srmt_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_eval PUBLIC srmt_env_core fmt::fmt Threads::Threads PRIVATE
                      nlohmann_json::nlohmann_json srmt_warnings)
