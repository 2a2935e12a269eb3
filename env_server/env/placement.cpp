// POGEMA's seeded placement of starts and goals (pogema/generator.py), on numpy's streams.
#include "env_server/env/placement.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

#include "common/util/numpy_random.hpp"

namespace srmt::env {

bool UsesPossiblePositions(const Grid& grid) {
  return !grid.possible_agents_xy().empty() && !grid.possible_targets_xy().empty();
}

namespace {

Placement FromPossiblePositions(const Grid& grid, int num_agents, uint64_t seed) {
  const size_t n = size_t(num_agents);
  if (grid.possible_agents_xy().size() < n || grid.possible_targets_xy().size() < n) {
    throw std::invalid_argument(
        fmt::format("num_agents = {}: the map marks only {} possible starts and {} possible goals",
                    n, grid.possible_agents_xy().size(), grid.possible_targets_xy().size()));
  }
  util::NumpyGenerator rng(seed);
  std::vector<Pos> starts = grid.possible_agents_xy();
  std::vector<Pos> targets = grid.possible_targets_xy();
  rng.Shuffle(starts);
  rng.Shuffle(targets);
  Placement out;
  out.starts.assign(starts.begin(), starts.begin() + long(n));
  out.targets.assign(targets.begin(), targets.begin() + long(n));
  out.possible_targets = std::move(targets);
  return out;
}

Placement FromComponents(const Grid& grid, const Components& components, int num_agents,
                         uint64_t seed) {
  std::vector<int32_t> order;
  order.reserve(size_t(grid.size()));
  for (int v = 0; v < grid.size(); ++v) {
    if (components.labels()[size_t(v)] != kNoComponent) order.push_back(v);
  }
  util::NumpyGenerator(seed).Shuffle(order);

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

}  // namespace

Placement GeneratePlacement(const Grid& grid, const Components& components, int num_agents,
                            uint64_t seed) {
  if (num_agents < 1) {
    throw std::invalid_argument(fmt::format("num_agents must be >= 1, got {}", num_agents));
  }
  if (UsesPossiblePositions(grid)) return FromPossiblePositions(grid, num_agents, seed);
  return FromComponents(grid, components, num_agents, seed);
}

}  // namespace srmt::env
