#include "actor/dds/weights_relay.hpp"

#include <spdlog/spdlog.h>

#include <exception>

namespace srmt::actor {

WeightsRelay::WeightsRelay(transport::Participant& fleet, transport::Participant& host,
                           const std::string& experiment)
    : upstream_(fleet, {.experiment = experiment}),
      downstream_(host, {.topic = transport::kRelayWeightsTopic, .keep_publish_time = true}) {
  thread_ = std::thread([this] {
    int64_t last = -1;
    while (!stop_.load()) {
      const auto w = upstream_.WaitNewer(last, std::chrono::milliseconds(200));
      if (!w || w->version <= last) continue;
      try {
        downstream_.Publish(*w);
        last = w->version;
        forwarded_.fetch_add(1);
      } catch (const std::exception& e) {
        spdlog::warn("weights relay: version {} not passed on: {}", w->version, e.what());
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    }
  });
}

WeightsRelay::~WeightsRelay() {
  stop_.store(true);
  thread_.join();
}

namespace {
DdsWeightsSourceOptions OnRelayTopic(DdsWeightsSourceOptions o) {
  o.topic = transport::kRelayWeightsTopic;
  return o;
}
}  // namespace

RelayedWeightsSource::RelayedWeightsSource(transport::Participant& host,
                                           transport::Participant& fleet,
                                           DdsWeightsSourceOptions options,
                                           std::chrono::milliseconds fallback)
    : fleet_(fleet),
      options_(std::move(options)),
      fallback_(fallback),
      relay_(host, OnRelayTopic(options_)) {}

DdsWeightsSource& RelayedWeightsSource::Active() const {
  std::lock_guard lock(mu_);
  if (direct_) return *direct_;
  const auto now = std::chrono::steady_clock::now();
  if (relay_.matched_writers() > 0) {
    unmatched_since_.reset();
    ever_matched_ = true;
    return relay_;
  }
  if (!unmatched_since_) unmatched_since_ = now;
  // A relay that never came gets 3x as long: its process may still be starting.
  const auto patience = ever_matched_ ? fallback_ : 3 * fallback_;
  if (now - *unmatched_since_ < patience) return relay_;
  spdlog::warn(
      "weights relay: no relay on this host for {:.0f} s; taking the weights from the "
      "learner",
      std::chrono::duration<double>(patience).count());
  direct_ = std::make_unique<DdsWeightsSource>(fleet_, options_);
  return *direct_;
}

std::shared_ptr<const rollout::WeightsSnapshot> RelayedWeightsSource::Newest() const {
  return Active().Newest();
}

std::shared_ptr<const rollout::WeightsSnapshot> RelayedWeightsSource::WaitNewer(
    int64_t version, const std::atomic<bool>& stop) {
  return Active().WaitNewer(version, stop);
}

bool RelayedWeightsSource::fell_back() const {
  std::lock_guard lock(mu_);
  return direct_ != nullptr;
}

int64_t RelayedWeightsSource::refused() const {
  std::lock_guard lock(mu_);
  return relay_.refused() + (direct_ ? direct_->refused() : 0);
}

std::string RelayedWeightsSource::last_refusal() const {
  std::lock_guard lock(mu_);
  if (direct_ && !direct_->last_refusal().empty()) return direct_->last_refusal();
  return relay_.last_refusal();
}

SessionWeights::SessionWeights(transport::Participant& fleet, transport::Participant* host,
                               const std::string& relay_role, const std::string& experiment,
                               const DdsWeightsSourceOptions& options,
                               std::chrono::milliseconds fallback) {
  if (host == nullptr) {
    direct_ = std::make_unique<DdsWeightsSource>(fleet, options);
    return;
  }
  if (relay_role == "forward") relay_ = std::make_unique<WeightsRelay>(fleet, *host, experiment);
  relayed_ = std::make_unique<RelayedWeightsSource>(*host, fleet, options, fallback);
}

rollout::WeightsSource& SessionWeights::source() {
  if (relayed_) return *relayed_;
  return *direct_;
}

int64_t SessionWeights::refused() const {
  return relayed_ ? relayed_->refused() : direct_->refused();
}

std::string SessionWeights::last_refusal() const {
  return relayed_ ? relayed_->last_refusal() : direct_->last_refusal();
}

transport::ParticipantConfig HostParticipantConfig(const transport::ParticipantConfig& fleet,
                                                   int relay_domain) {
  transport::ParticipantConfig host = fleet;
  host.participant_profile = transport::kHostParticipantProfile;
  host.participant_profile_fallback.clear();
  host.domain_id = relay_domain;
  host.name = fleet.name + "-relay";
  return host;
}

}  // namespace srmt::actor
