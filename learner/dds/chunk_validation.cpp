// ValidateChunk.
#include "learner/dds/chunk_validation.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

#include "common/rollout/chunk_message.hpp"
#include "common/util/enum_names.hpp"
#include "learner/core/value_ranges.hpp"

namespace srmt::learner {
namespace {

ChunkVerdict Fault(ChunkFault f, std::string detail) { return {f, std::move(detail)}; }

// Index of the first non-finite element, or -1.
int64_t FirstNonFinite(std::span<const float> v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return int64_t(i);
  return -1;
}

// In ChunkFault order.
constexpr const char* kChunkFaultNames[] = {"ok",   "experiment", "header",        "shape",
                                            "size", "non_finite", "range",         "action",
                                            "flag", "log_prob",   "future_version"};
static_assert(std::size(kChunkFaultNames) == size_t(ChunkFault::kCount_), "a fault unnamed");

}  // namespace

const char* ChunkFaultName(ChunkFault f) { return util::NameIn(kChunkFaultNames, f); }

ChunkVerdict ValidateChunk(const transport::TrajectoryMessage& c, const ChunkExpectation& x,
                           int64_t learner_version) {
  if (c.experiment != x.experiment) {
    return Fault(ChunkFault::kExperiment,
                 fmt::format("experiment '{}', expected '{}'", c.experiment, x.experiment));
  }
  if (c.worker_id < 0 || c.env_id < 0 || c.env_id >= rollout::kMaxEnvsPerWorker ||
      c.sequence_number < 0 || c.sequence_number > (int64_t(1) << 40) || c.weights_version < 0) {
    return Fault(ChunkFault::kHeader,
                 fmt::format("worker {} env {} sequence {} weights version {}", c.worker_id,
                             c.env_id, c.sequence_number, c.weights_version));
  }
  const rollout::ChunkShape& s = x.shape;
  const std::vector<int32_t> obs_shape = {s.obs_channels, s.obs_size, s.obs_size};
  if (c.rollout != s.rollout || c.num_agents != s.num_agents || c.obs_shape != obs_shape ||
      c.hidden_size != s.hidden_size || c.history_len != s.history_len ||
      c.shared_memory_size != s.num_agents || c.num_actions != s.num_actions) {
    return Fault(ChunkFault::kShape,
                 fmt::format("T {} A {} obs {} H {} L {} S {} N {}, expected T {} A {} obs {} H {} "
                             "L {} S {} N {}",
                             c.rollout, c.num_agents, fmt::join(c.obs_shape, "x"), c.hidden_size,
                             c.history_len, c.shared_memory_size, c.num_actions, s.rollout,
                             s.num_agents, fmt::join(obs_shape, "x"), s.hidden_size, s.history_len,
                             s.num_agents, s.num_actions));
  }
  // From here on the header is the expectation's, so sizes are small products of sane numbers.
  ChunkVerdict size_fault;
  rollout::ForEachMessageArray(c, [&](const rollout::ChunkArray& a, const auto& v) {
    if (size_fault.ok() && int64_t(v.size()) != a.elements(s)) {
      size_fault = Fault(ChunkFault::kSize, fmt::format("{} has {} elements, expected {}",
                                                        a.message_name, v.size(), a.elements(s)));
    }
  });
  if (!size_fault.ok()) return size_fault;
  // Every byte array of the layout is a 0/1 flag, every float array must be finite.
  ChunkVerdict flag_fault;
  rollout::ForEachMessageArray(c, [&](const rollout::ChunkArray& a, const auto& v) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, uint8_t>) {
      for (size_t i = 0; i < v.size() && flag_fault.ok(); ++i) {
        if (v[i] > 1) {
          flag_fault =
              Fault(ChunkFault::kFlag, fmt::format("{}[{}] = {}", a.message_name, i, int(v[i])));
        }
      }
    }
  });
  if (!flag_fault.ok()) return flag_fault;
  for (size_t i = 0; i < c.actions.size(); ++i) {
    if (c.actions[i] < 0 || c.actions[i] >= s.num_actions) {
      return Fault(ChunkFault::kAction, fmt::format("actions[{}] = {}, expected 0..{}", i,
                                                    c.actions[i], s.num_actions - 1));
    }
  }
  ChunkVerdict float_fault;
  rollout::ForEachMessageArray(c, [&](const rollout::ChunkArray& a, const auto& v) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, float>) {
      const int64_t i = float_fault.ok() ? FirstNonFinite(v) : -1;
      if (i >= 0) {
        float_fault = Fault(ChunkFault::kNonFinite,
                            fmt::format("{}[{}] = {}", a.message_name, i, v[size_t(i)]));
      }
    }
  });
  if (!float_fault.ok()) return float_fault;
  // log pi(a) <= 0; a little slack for rounding in the actor's log-softmax.
  for (size_t i = 0; i < c.log_probs.size(); ++i) {
    if (c.log_probs[i] > 1e-4f) {
      return Fault(ChunkFault::kLogProb, fmt::format("log_probs[{}] = {}", i, c.log_probs[i]));
    }
  }
  ChunkVerdict range_fault;
  rollout::ForEachMessageArray(c, [&](const rollout::ChunkArray& a, const auto& v) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, float>) {
      if (!range_fault.ok()) return;
      if (auto bad = OutOfRange(a.message_name, v)) {
        range_fault = Fault(ChunkFault::kRange, std::move(*bad));
      }
    }
  });
  if (!range_fault.ok()) return range_fault;
  if (c.weights_version > learner_version) {
    return Fault(ChunkFault::kFutureVersion,
                 fmt::format("weights version {} is newer than the learner's {}", c.weights_version,
                             learner_version));
  }
  return {};
}

}  // namespace srmt::learner
