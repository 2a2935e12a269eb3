// Weights through one actor per host (docs/scale.md): where the network carries no multicast,
// the learner sends each version once per host instead of once per actor. The host's relay
// actor takes them from the learner (WeightsRelay) and publishes them on a participant of the
// host's loopback interface (transport::kHostParticipantProfile, kRelayWeightsTopic); every actor
// of the host, the relay's own included, reads them there (RelayedWeightsSource), and turns to
// the learner when the relay is gone.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "actor/dds/dds_seam.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/weights_channel.hpp"

namespace srmt::actor {

// Passes every newer weights version of the fleet participant's weights topic on to the host
// participant's relay topic, with the learner's publish time, until destroyed.
class WeightsRelay {
 public:
  WeightsRelay(transport::Participant& fleet, transport::Participant& host,
               const std::string& experiment);
  ~WeightsRelay();
  int64_t forwarded() const { return forwarded_.load(); }

 private:
  transport::WeightsReader upstream_;
  transport::WeightsWriter downstream_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> forwarded_{0};
  std::thread thread_;
};

// The host relay's weights; when the relay's writer has not been matched for `fallback` (3x
// that before it was ever matched), the learner's own (for the rest of this source's life,
// said once in the log).
class RelayedWeightsSource : public rollout::WeightsSource {
 public:
  RelayedWeightsSource(transport::Participant& host, transport::Participant& fleet,
                       DdsWeightsSourceOptions options, std::chrono::milliseconds fallback);

  std::shared_ptr<const rollout::WeightsSnapshot> Newest() const override;
  std::shared_ptr<const rollout::WeightsSnapshot> WaitNewer(int64_t version,
                                                            const std::atomic<bool>& stop) override;
  bool fell_back() const;
  int64_t refused() const;
  std::string last_refusal() const;

 private:
  DdsWeightsSource& Active() const;

  transport::Participant& fleet_;
  DdsWeightsSourceOptions options_;  // the learner's topic
  std::chrono::milliseconds fallback_;
  mutable DdsWeightsSource relay_;
  mutable std::mutex mu_;
  mutable std::unique_ptr<DdsWeightsSource> direct_;  // made on falling back
  mutable std::optional<std::chrono::steady_clock::time_point> unmatched_since_;
  mutable bool ever_matched_ = false;
};

// The weights of one session of an actor: from the learner (`host` null), or through the
// host's relay (`relay_role` "forward": this actor is the relay and runs its WeightsRelay).
class SessionWeights {
 public:
  SessionWeights(transport::Participant& fleet, transport::Participant* host,
                 const std::string& relay_role, const std::string& experiment,
                 const DdsWeightsSourceOptions& options, std::chrono::milliseconds fallback);
  rollout::WeightsSource& source();
  int64_t refused() const;
  std::string last_refusal() const;
  bool fell_back() const { return relayed_ && relayed_->fell_back(); }
  int64_t forwarded() const { return relay_ ? relay_->forwarded() : 0; }

 private:
  std::unique_ptr<WeightsRelay> relay_;
  std::unique_ptr<DdsWeightsSource> direct_;
  std::unique_ptr<RelayedWeightsSource> relayed_;
};

// The host relay's participant config: the fleet's, with the loopback-only host profile on
// `relay_domain`.
transport::ParticipantConfig HostParticipantConfig(const transport::ParticipantConfig& fleet,
                                                   int relay_domain);

}  // namespace srmt::actor
