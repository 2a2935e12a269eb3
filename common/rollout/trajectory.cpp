// Sizing and checking a trajectory chunk's arrays against its shape.
#include "common/rollout/trajectory.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <type_traits>

namespace srmt::rollout {
namespace {

template <typename V>
void CheckSize(const V& v, int64_t expected, const char* name) {
  if (int64_t(v.size()) != expected) {
    throw std::invalid_argument(
        fmt::format("TrajectoryChunk.{}: expected {} elements, got {}", name, expected, v.size()));
  }
}

}  // namespace

void TrajectoryChunk::Allocate(const ChunkShape& s) {
  shape = s;
  ForEachArray(*this, [&](const ChunkArray& a, auto& v) { v.assign(size_t(a.elements(s)), 0); });
}

void TrajectoryChunk::CheckSizes() const {
  const ChunkShape& s = shape;
  if (s.rollout < 1 || s.num_agents < 1 || s.obs_channels < 1 || s.obs_size < 1 ||
      s.hidden_size < 1 || s.history_len < 0 || s.num_actions < 1) {
    throw std::invalid_argument(fmt::format(
        "TrajectoryChunk.shape: bad sizes T={} A={} C={} m={} H={} L={} N={}", s.rollout,
        s.num_agents, s.obs_channels, s.obs_size, s.hidden_size, s.history_len, s.num_actions));
  }
  ForEachArray(*this,
               [&](const ChunkArray& a, const auto& v) { CheckSize(v, a.elements(s), a.name); });
}

int64_t ChunkBytes(const ChunkShape& shape) {
  const TrajectoryChunk empty;
  int64_t bytes = 0;
  ForEachArray(empty, [&](const ChunkArray& a, const auto& v) {
    bytes += a.elements(shape) * int64_t(sizeof(typename std::decay_t<decltype(v)>::value_type));
  });
  return bytes;
}

}  // namespace srmt::rollout
