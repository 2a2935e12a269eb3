# Google Benchmark executables; each states what it compares in its heading comment.
find_package(benchmark REQUIRED)

add_executable(bench_map_bfs bench_map_bfs.cpp)
target_compile_definitions(bench_map_bfs PRIVATE SRMT_DATA_DIR="${SRMT_DATA_DIR}")
target_link_libraries(bench_map_bfs PRIVATE srmt_map benchmark::benchmark srmt_warnings)

# DDS transport vs memcpy on one host (weights broadcast to N reader processes, trajectory chunks).
if(TARGET srmt_transport)
  add_executable(bench_transport bench_transport.cpp)
  target_link_libraries(bench_transport PRIVATE srmt_transport srmt_rollout_messages srmt_checkpoint srmt_model_core CLI11::CLI11 fmt::fmt
                        srmt_warnings)
endif()

# Decentralised execution: step latency with one srmt_agent process per agent.
if(TARGET srmt_decentralised_eval)
  add_executable(bench_decentralised bench_decentralised.cpp)
  target_link_libraries(bench_decentralised PRIVATE srmt_decentralised_eval CLI11::CLI11 fmt::fmt
                        srmt_warnings)
endif()

# Data-parallel training's communication per rank (under mpirun): gradient sums, experience.
add_executable(bench_data_parallel bench_data_parallel.cpp)
target_link_libraries(bench_data_parallel PRIVATE srmt_learner_mpi srmt_config srmt_model_core
                      CLI11::CLI11 fmt::fmt srmt_warnings)

# The encoder's 3x3 convolution: im2col vs Winograd F(2x2,3x3), forward and backward.
add_executable(bench_conv bench_conv.cpp)
target_link_libraries(bench_conv PRIVATE srmt_nn benchmark::benchmark srmt_warnings)

# DAgger against plain cloning of PIBT on lifelong MAPF: held-out throughput, paired difference.
if(TARGET srmt_trainer AND TARGET srmt_actor_core)
  add_executable(bench_dagger bench_dagger.cpp)
  target_compile_definitions(bench_dagger PRIVATE
                             SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
  target_link_libraries(bench_dagger PRIVATE srmt_trainer srmt_actor_core srmt_env_eval
                        CLI11::CLI11 fmt::fmt srmt_warnings)
endif()
