// DdsChunkSink and DdsWeightsSource.
#include "actor/dds/dds_seam.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/rollout/chunk_message.hpp"
#include "common/util/json_input.hpp"

namespace srmt::actor {

using Clock = std::chrono::steady_clock;

DdsChunkSink::DdsChunkSink(transport::Participant& participant, DdsChunkSinkOptions options,
                           const std::atomic<bool>* stop)
    : options_(std::move(options)),
      stop_(stop),
      writer_(participant, {.profile = options_.profile, .push_bound = options_.push_bound}) {
  spdlog::info("trajectory chunks: {} path (profile {})", writer_.zero_copy() ? "zero-copy" : "CDR",
               options_.profile);
}

bool DdsChunkSink::Push(rollout::TrajectoryChunk chunk) {
  if (stop_ && stop_->load()) return false;
  int64_t sequence = 0;
  {
    std::lock_guard lock(mu_);
    sequence = next_sequence_[{chunk.worker_id, chunk.env_index}]++;
  }
  const bool sent =
      writer_.Push(rollout::ToMessage(std::move(chunk), options_.experiment, sequence), stop_);
  return sent || !(stop_ && stop_->load());
}

DdsWeightsSource::DdsWeightsSource(transport::Participant& participant,
                                   DdsWeightsSourceOptions options)
    : options_(std::move(options)),
      participant_(participant),
      reader_(std::make_shared<transport::WeightsReader>(participant, ReaderOptions())) {}

transport::WeightsReaderOptions DdsWeightsSource::ReaderOptions() const {
  return {.topic = options_.topic,
          .experiment = options_.experiment,
          .publisher = options_.learner,
          .on_newest = options_.on_newest};
}

std::shared_ptr<transport::WeightsReader> DdsWeightsSource::Reader() const {
  std::lock_guard lock(reader_mu_);
  return reader_;
}

std::shared_ptr<const rollout::WeightsSnapshot> DdsWeightsSource::Convert(
    const std::shared_ptr<const transport::WeightsMessage>& message) const {
  std::lock_guard lock(mu_);
  if (!message || (cached_ && cached_->version >= message->version)) return cached_;
  std::string problem;
  if (int64_t(message->params.size()) != options_.num_params) {
    problem =
        fmt::format("{} parameters, the model has {}", message->params.size(), options_.num_params);
  } else if (!options_.model_config.empty()) {
    try {
      const nlohmann::json theirs = util::ParseJson(message->model_config, "model_config");
      const nlohmann::json ours = util::ParseJson(options_.model_config, "model_config");
      if (theirs != ours) {
        std::string diff;
        for (const auto& [key, value] : ours.items()) {
          if (!theirs.contains(key) || theirs[key] != value) {
            diff += fmt::format("{}{} {} (ours {})", diff.empty() ? "" : ", ", key,
                                theirs.contains(key) ? util::JsonExcerpt(theirs[key]) : "missing",
                                util::JsonExcerpt(value));
          }
        }
        problem = fmt::format("another model: {}", diff.empty() ? "extra keys" : diff);
      }
    } catch (const std::invalid_argument& e) {
      problem = e.what();
    }
  }
  if (problem.empty()) {
    const auto bad = std::find_if(message->params.begin(), message->params.end(),
                                  [](float w) { return !std::isfinite(w); });
    if (bad != message->params.end()) {
      problem = fmt::format("parameter {} is {}", bad - message->params.begin(), *bad);
    }
  }
  if (!problem.empty()) {
    if (refused_version_ != message->version) {
      refused_version_ = message->version;
      refused_.fetch_add(1);
      last_refusal_ = fmt::format("weights version {} refused: {}", message->version, problem);
      spdlog::warn("{}", last_refusal_);
    }
    return cached_;
  }
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->version = message->version;
  snap->params = message->params;
  cached_ = std::move(snap);
  return cached_;
}

std::shared_ptr<const rollout::WeightsSnapshot> DdsWeightsSource::Newest() const {
  return Convert(Reader()->Newest());
}

std::shared_ptr<const rollout::WeightsSnapshot> DdsWeightsSource::WaitNewer(
    int64_t version, const std::atomic<bool>& stop) {
  auto snap = Newest();
  if (snap && snap->version > version) return snap;
  // Patience already spent on this version, or on one of the last free_run_versions: keep
  // collecting on the newest until a newer one comes.
  if (version >= 0 && (patience_spent_on_ == version || version < free_run_below_)) return snap;
  // Three times the usual wait, so a slow update is waited for; only waits that ended with
  // new weights count, so a fleet short of actors does not stretch its own patience.
  const auto patience = std::max<Clock::duration>(
      options_.patience, std::chrono::duration_cast<Clock::duration>(3 * usual_wait_));
  const auto start = Clock::now();
  const auto deadline = start + patience;
  auto arrived = [&](std::shared_ptr<const rollout::WeightsSnapshot> s) {
    const std::chrono::duration<double> waited = Clock::now() - start;
    if (version >= 0) {  // the wait for the first weights is start-up, not an update
      usual_wait_ = usual_wait_.count() == 0 ? waited : 0.7 * usual_wait_ + 0.3 * waited;
    }
    return s;
  };
  // The first weights' re-match: counted from when a writer is matched, the wait doubling each
  // time (so weights too big to arrive within one wait on a slow link still arrive).
  Clock::duration rematch_wait = options_.first_weights_rematch;
  std::optional<Clock::time_point> matched_since;
  while (!stop.load()) {
    const std::shared_ptr<transport::WeightsReader> reader = Reader();
    snap = Convert(reader->WaitNewer(version, std::chrono::milliseconds(100)));
    if (snap && snap->version > version) return arrived(snap);
    if (reader->matched_writers() == 0) {
      matched_since.reset();
    } else if (!matched_since) {
      matched_since = Clock::now();
    }
    if (version < 0 && rematch_wait.count() > 0 && matched_since &&
        Clock::now() - *matched_since >= rematch_wait) {
      // A writer is matched but its newest never came: start the match over with a new reader.
      auto fresh = std::make_shared<transport::WeightsReader>(participant_, ReaderOptions());
      {
        std::lock_guard lock(reader_mu_);
        reader_ = std::move(fresh);
      }
      rematches_.fetch_add(1);
      const std::string refusal = last_refusal();
      if (!refusal.empty()) {
        spdlog::warn("no first weights {:.1f} s after a learner's writer matched: {}",
                     std::chrono::duration<double>(rematch_wait).count(), refusal);
      } else {
        spdlog::info(
            "no first weights {:.1f} s after a learner's writer matched: weights reader made "
            "anew (Fast DDS can miss a late joiner's sample)",
            std::chrono::duration<double>(rematch_wait).count());
      }
      matched_since.reset();
      rematch_wait = std::min<Clock::duration>(2 * rematch_wait, std::chrono::seconds(80));
    }
    if (version >= 0 && options_.patience.count() > 0 && Clock::now() >= deadline) {
      patience_spent_on_ = version;
      free_run_below_ = version + 1 + options_.free_run_versions;
      patience_expired_.fetch_add(1);
      spdlog::info(
          "no weights newer than version {} for {:.1f} s (an actor short?): collecting on it, "
          "and not waiting for new weights up to version {}",
          version, std::chrono::duration<double>(patience).count(), free_run_below_ - 1);
      return snap;
    }
  }
  return Newest();
}

}  // namespace srmt::actor
