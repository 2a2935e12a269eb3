// Topic names and the XML profile names every deploy/profiles/*.xml file defines.
#pragma once

namespace srmt::transport {

inline constexpr const char* kWeightsTopic = "srmt/weights";
inline constexpr const char* kTrajectoryTopic = "srmt/trajectories";
inline constexpr const char* kMetricsTopic = "srmt/metrics";
inline constexpr const char* kStatusTopic = "srmt/status";
// The learner's status again, for its actors only: actors read this, not kStatusTopic, so no
// actor reads what another actor writes and, through the Discovery Server, actors never
// discover each other (a fleet of N actors costs N matches, not N^2; docs/scale.md).
inline constexpr const char* kLearnerStatusTopic = "srmt/status/learner";
// The weights again, on one actor host, from its relay actor to the others (docs/scale.md).
inline constexpr const char* kRelayWeightsTopic = "srmt/weights/host";

// Every profiles file defines these names, so choosing a deployment is choosing a file.
inline constexpr const char* kParticipantProfile = "srmt_participant";
// The weights relay's shared-memory participant on an actor host (deploy/profiles/multihost.xml
// only).
inline constexpr const char* kHostParticipantProfile = "srmt_host_participant";
inline constexpr const char* kWeightsWriterProfile = "srmt_weights_writer";
inline constexpr const char* kWeightsReaderProfile = "srmt_weights_reader";
inline constexpr const char* kTrajectoryWriterProfile = "srmt_trajectory_writer";
inline constexpr const char* kTrajectoryReaderProfile = "srmt_trajectory_reader";
inline constexpr const char* kMetricsWriterProfile = "srmt_metrics_writer";
inline constexpr const char* kMetricsReaderProfile = "srmt_metrics_reader";
inline constexpr const char* kStatusWriterProfile = "srmt_status_writer";
inline constexpr const char* kStatusReaderProfile = "srmt_status_reader";
inline constexpr const char* kDecentWriterProfile = "srmt_decent_writer";
inline constexpr const char* kDecentReaderProfile = "srmt_decent_reader";

// Zero-copy weights and trajectory chunks on one host (docs/transport.md#zero-copy-on-one-host):
// a writer (reader) made with profile P uses the plain block type over data-sharing, on the
// topic's name + kBlockTopicSuffix, when the loaded file also defines P + kZeroCopySuffix
// (deploy/profiles/local.xml does); otherwise the CDR type.
inline constexpr const char* kZeroCopySuffix = "_zero_copy";
inline constexpr const char* kBlockTopicSuffix = "/blocks";
// Zero-copy trajectory chunks: the learner's credits to the actors, on the block topic's name
// + kCreditsTopicSuffix, with these profiles (only files with zero-copy profiles define them).
inline constexpr const char* kCreditsTopicSuffix = "/credits";
inline constexpr const char* kCreditsWriterProfile = "srmt_trajectory_credits_writer";
inline constexpr const char* kCreditsReaderProfile = "srmt_trajectory_credits_reader";

// Only files with a shared-memory transport define this one: a participant of a process whose
// samples are small (a decentralised agent or env server) with a small segment, where 64 of
// them must fit in memory; elsewhere such a process asks for it with kParticipantProfile as
// ParticipantConfig::participant_profile_fallback.
inline constexpr const char* kSmallParticipantProfile = "srmt_small_participant";

}  // namespace srmt::transport
