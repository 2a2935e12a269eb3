// POGEMA-style seeded placement of starts and goals.
#include "env_server/env/placement.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

#include "common/util/rng.hpp"

namespace srmt::env {

Placement GeneratePlacement(const Grid& grid, const Components& components, int num_agents,
                            uint64_t seed) {
  if (num_agents < 1) {
    throw std::invalid_argument(fmt::format("num_agents must be >= 1, got {}", num_agents));
  }
  std::vector<int32_t> order;
  order.reserve(size_t(grid.size()));
  for (int v = 0; v < grid.size(); ++v) {
    if (components.labels()[size_t(v)] != kNoComponent) order.push_back(v);
  }
  util::Rng rng(seed);
  for (size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[rng.Below(i)]);
  }

  // A start reserves two cells of its component (itself and a future goal); a later cell of the
  // same component answers the most recent open request (POGEMA pops the last one).
  std::vector<int64_t> unreserved(size_t(components.count()));
  for (int k = 0; k < components.count(); ++k) {
    unreserved[size_t(k)] = components.Size(k);
  }
  std::vector<std::vector<int32_t>> requests(size_t(components.count()));
  Placement out;
  std::vector<int32_t> goal_of(size_t(num_agents), -1);
  int done = 0;
  for (const int32_t v : order) {
    const int32_t id = components.labels()[size_t(v)];
    if (!requests[size_t(id)].empty()) {
      goal_of[size_t(requests[size_t(id)].back())] = v;
      requests[size_t(id)].pop_back();
      ++done;
      continue;
    }
    if (int(out.starts.size()) >= num_agents) {
      if (done >= num_agents) break;
      continue;
    }
    if (unreserved[size_t(id)] >= 2) {
      unreserved[size_t(id)] -= 2;
      requests[size_t(id)].push_back(int32_t(out.starts.size()));
      out.starts.push_back(grid.At(v));
    }
  }
  if (int(out.starts.size()) < num_agents || done < num_agents) {
    throw std::invalid_argument(fmt::format(
        "num_agents = {}: the {}x{} map cannot hold that many start/goal pairs (placed {})",
        num_agents, grid.rows(), grid.cols(), done));
  }
  out.targets.reserve(size_t(num_agents));
  for (int32_t g : goal_of) out.targets.push_back(grid.At(g));
  return out;
}

}  // namespace srmt::env
