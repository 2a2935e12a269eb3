// ValidateChunk.
#include "learner/dds/chunk_validation.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

#include "actor/dds/chunk_message.hpp"
#include "learner/core/value_ranges.hpp"

namespace srmt::learner {
namespace {

ChunkVerdict Fault(ChunkFault f, std::string detail) { return {f, std::move(detail)}; }

template <class T>
bool SizeIs(const std::vector<T>& v, int64_t n) {
  return int64_t(v.size()) == n;
}

// Index of the first non-finite element, or -1.
int64_t FirstNonFinite(std::span<const float> v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return int64_t(i);
  return -1;
}

}  // namespace

const char* ChunkFaultName(ChunkFault f) {
  switch (f) {
    case ChunkFault::kOk:
      return "ok";
    case ChunkFault::kExperiment:
      return "experiment";
    case ChunkFault::kHeader:
      return "header";
    case ChunkFault::kShape:
      return "shape";
    case ChunkFault::kSize:
      return "size";
    case ChunkFault::kNonFinite:
      return "non_finite";
    case ChunkFault::kRange:
      return "range";
    case ChunkFault::kAction:
      return "action";
    case ChunkFault::kFlag:
      return "flag";
    case ChunkFault::kLogProb:
      return "log_prob";
    case ChunkFault::kFutureVersion:
      return "future_version";
    case ChunkFault::kCount_:
      break;
  }
  return "?";
}

ChunkVerdict ValidateChunk(const transport::TrajectoryMessage& c, const ChunkExpectation& x,
                           int64_t learner_version) {
  if (c.experiment != x.experiment) {
    return Fault(ChunkFault::kExperiment,
                 fmt::format("experiment '{}', expected '{}'", c.experiment, x.experiment));
  }
  if (c.worker_id < 0 || c.env_id < 0 || c.env_id >= dds::kMaxEnvsPerWorker ||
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
  const int64_t T = s.rollout, A = s.num_agents, H = s.hidden_size;
  const int64_t in = (T + 1) * A, out = T * A;
  struct Size {
    const char* name;
    int64_t actual, expected;
  };
  const Size sizes[] = {
      {"observations", int64_t(c.observations.size()), in * s.obs_floats()},
      {"memory", int64_t(c.memory.size()), in * H},
      {"history", int64_t(c.history.size()), in * s.history_len * H},
      {"shared_memory", int64_t(c.shared_memory.size()), in * H},
      {"first_step", int64_t(c.first_step.size()), in},
      {"actions", int64_t(c.actions.size()), out},
      {"log_probs", int64_t(c.log_probs.size()), out},
      {"logits", int64_t(c.logits.size()), out * s.num_actions},
      {"values", int64_t(c.values.size()), out},
      {"rewards", int64_t(c.rewards.size()), out},
      {"dones", int64_t(c.dones.size()), out},
      {"time_outs", int64_t(c.time_outs.size()), out},
      {"valids", int64_t(c.valids.size()), out},
  };
  for (const Size& z : sizes) {
    if (z.actual != z.expected) {
      return Fault(ChunkFault::kSize,
                   fmt::format("{} has {} elements, expected {}", z.name, z.actual, z.expected));
    }
  }
  const std::pair<const char*, const std::vector<uint8_t>*> flags[] = {
      {"first_step", &c.first_step},
      {"dones", &c.dones},
      {"time_outs", &c.time_outs},
      {"valids", &c.valids}};
  for (const auto& [name, v] : flags) {
    for (size_t i = 0; i < v->size(); ++i) {
      if ((*v)[i] > 1) {
        return Fault(ChunkFault::kFlag, fmt::format("{}[{}] = {}", name, i, int((*v)[i])));
      }
    }
  }
  for (size_t i = 0; i < c.actions.size(); ++i) {
    if (c.actions[i] < 0 || c.actions[i] >= s.num_actions) {
      return Fault(ChunkFault::kAction, fmt::format("actions[{}] = {}, expected 0..{}", i,
                                                    c.actions[i], s.num_actions - 1));
    }
  }
  const std::pair<const char*, const std::vector<float>*> floats[] = {
      {"observations", &c.observations},
      {"memory", &c.memory},
      {"history", &c.history},
      {"shared_memory", &c.shared_memory},
      {"log_probs", &c.log_probs},
      {"logits", &c.logits},
      {"values", &c.values},
      {"rewards", &c.rewards}};
  for (const auto& [name, v] : floats) {
    const int64_t i = FirstNonFinite(*v);
    if (i >= 0) {
      return Fault(ChunkFault::kNonFinite, fmt::format("{}[{}] = {}", name, i, (*v)[size_t(i)]));
    }
  }
  // log pi(a) <= 0; a little slack for rounding in the actor's log-softmax.
  for (size_t i = 0; i < c.log_probs.size(); ++i) {
    if (c.log_probs[i] > 1e-4f) {
      return Fault(ChunkFault::kLogProb, fmt::format("log_probs[{}] = {}", i, c.log_probs[i]));
    }
  }
  for (const auto& [name, v] : floats) {
    if (auto bad = OutOfRange(name, *v)) return Fault(ChunkFault::kRange, std::move(*bad));
  }
  if (c.weights_version > learner_version) {
    return Fault(ChunkFault::kFutureVersion,
                 fmt::format("weights version {} is newer than the learner's {}", c.weights_version,
                             learner_version));
  }
  return {};
}

}  // namespace srmt::learner
