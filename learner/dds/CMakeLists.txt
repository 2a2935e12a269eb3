# The learner side of the actor-learner seam over DDS (ChunkSource with chunk validation,
# WeightsPublisher, EpisodeReports from the actors' metrics).
add_library(srmt_learner_dds STATIC chunk_validation.cpp dds_learner_seam.cpp)
target_include_directories(srmt_learner_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_dds PUBLIC srmt_trainer srmt_rollout_messages srmt_transport
                      srmt_rollout PRIVATE spdlog::spdlog fmt::fmt srmt_warnings)
