# The POGEMA-compatible environment: config, padded map, collisions, metrics, the environment,
# the vectorised pool and the baseline policies.
add_library(srmt_env_core STATIC
  env_config.cpp
  placement.cpp
  padded_map.cpp
  collision.cpp
  metrics.cpp
  environment.cpp
  env_pool.cpp
  policies.cpp
  pibt.cpp
  follower_planner.cpp
  episodes.cpp
)
target_include_directories(srmt_env_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_env_core PUBLIC srmt_map srmt_rollout srmt_config srmt_util fmt::fmt Threads::Threads
  PRIVATE srmt_warnings)
