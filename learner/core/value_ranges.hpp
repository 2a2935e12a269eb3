// The widest values a sound actor puts in a trajectory chunk, far beyond what the environments
// and the model produce (rewards are at most 1 per step, observations 0/1, logits and hidden
// states O(10)) and far below what overflows an update's float sums (rewards of 3e38 did).
// Checked by the DDS chunk validation and again by PpoLearner::Add, whatever the transport.
#pragma once

#include <fmt/format.h>

#include <optional>
#include <span>
#include <string>

namespace srmt::learner {

struct ValueRange {
  const char* field;
  float lo, hi;
};

inline constexpr ValueRange kChunkValueRanges[] = {
    {"observations", -1e3f, 1e3f}, {"history", -1e4f, 1e4f}, {"shared_memory", -1e4f, 1e4f},
    {"log_probs", -1e5f, 1e-4f},   {"logits", -1e4f, 1e4f},  {"values", -1e6f, 1e6f},
    {"rewards", -1e4f, 1e4f},
};

inline const ValueRange& ChunkValueRange(std::string_view field) {
  for (const ValueRange& r : kChunkValueRanges) {
    if (field == r.field) return r;
  }
  throw std::invalid_argument(fmt::format("no value range for chunk field '{}'", field));
}

// "field[i] = v, outside [lo, hi]" for the first value out of the field's range (NaN
// included), or nothing.
inline std::optional<std::string> OutOfRange(std::string_view field, std::span<const float> v) {
  const ValueRange& r = ChunkValueRange(field);
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= r.lo && v[i] <= r.hi)) {
      return fmt::format("{}[{}] = {}, outside [{}, {}]", field, i, v[i], r.lo, r.hi);
    }
  }
  return std::nullopt;
}

}  // namespace srmt::learner
