# Trajectory chunks and the actor-learner seam (ChunkSink, WeightsSource) with its in-process
# implementation; plain C++ types only (the DDS transport serialises these).
add_library(srmt_rollout STATIC trajectory.cpp in_process.cpp)
target_include_directories(srmt_rollout PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_rollout PUBLIC srmt_util Threads::Threads PRIVATE fmt::fmt
                      srmt_warnings)
