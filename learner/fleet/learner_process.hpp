// srmt_learner's run: the learner loop (learner/trainer/learner_loop.hpp) over the DDS seam
// (learner/dds), a heartbeat on the status topic ("training", then "finished"), and fleet
// metrics (policy lag, per-worker throughput, rejected chunks) on the metrics topic and the
// progress stream.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "common/config/config.hpp"
#include "common/fleet/fleet_member.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "learner/dds/dds_learner_seam.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {

// The run's settings (LearnerRunSettings; run_dir also gets fleet.json; a resumed run has no
// actor states: the actors start over on the resumed weights) and the fleet's.
struct LearnerProcessOptions : LearnerRunSettings, fleet::FleetMemberOptions {
  double metrics_every_s = 2.0;  // fleet metrics on the metrics topic
  // Before training: listen this long for another learner of the experiment on the domain
  // (both would take the same chunks and the actors would switch between them): if one is
  // heard, refuse to start. 0: do not look.
  double rival_probe_s = 2.0;
  const std::atomic<bool>* stop = nullptr;  // signal handler's flag
  // A deaf learner heals itself: when live actors' heartbeats say they keep working
  // (DeafWatch: agent_steps or chunks_dropped grow) but DDS has delivered no chunk for this
  // long, the trajectory reader is replaced by one on a new participant
  // (DdsChunkSource::RequestHeal), said in the log and counted (reader_heals). 0: never.
  double heal_deaf_after_s = 20.0;
  // Called with the chunk source once it exists, before training (tests inject faults).
  std::function<void(DdsChunkSource&)> on_chunk_source;
};

struct LearnerProcessResult {
  LearnerLoopResult loop;
  ChunkSourceStats chunks;
  transport::TrajectoryReaderStats reader;
  int64_t malformed_episode_samples = 0;
  int64_t refused_episodes = 0;  // reported by workers whose chunks were refused: not counted
  int64_t reader_heals = 0;
};

LearnerProcessResult RunLearnerProcess(const LearnerProcessOptions& options);

}  // namespace srmt::learner
