# srmt_eval: a checkpoint or a baseline evaluated with tables and plots; srmt_train's
# end-of-run Bottleneck evaluation.
add_library(srmt_policy_eval STATIC policy_eval.cpp bottleneck_eval.cpp)
target_include_directories(srmt_policy_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_policy_eval PUBLIC srmt_actor_core srmt_model_core srmt_env_eval srmt_benchmark fmt::fmt
                      PRIVATE srmt_warnings)
add_executable(srmt_eval main.cpp)
target_link_libraries(srmt_eval PRIVATE srmt_policy_eval srmt_render srmt_env_cli srmt_checkpoint CLI11::CLI11
                      srmt_warnings)
# srmt_eval --decentralised: the env server in process, one srmt_agent process per agent.
add_library(srmt_decentralised_eval STATIC decentralised_eval.cpp)
target_include_directories(srmt_decentralised_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_decentralised_eval PUBLIC srmt_policy_eval srmt_env_dds
                      PRIVATE srmt_transport fmt::fmt srmt_warnings)
target_compile_definitions(srmt_decentralised_eval
                           PRIVATE SRMT_DEFAULT_DDS_PROFILES="${SRMT_DDS_PROFILES_DIR}/local.xml")
target_link_libraries(srmt_eval PRIVATE srmt_decentralised_eval)
