// Helpers shared by the environment tests: building small hand-made episodes.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "env_server/env/environment.hpp"

namespace srmt::env::testing {

// An environment over a string map with its own buffers, reset on construction.
struct Episode {
  Episode(const std::string& map, EnvConfig config)
      : env(Grid::FromString(map), std::move(config)), buffers(env.num_agents(), env.obs_radius()) {
    env.Reset(buffers.view());
  }
  void Step(std::vector<int32_t> actions) { env.Step(actions, buffers.view()); }
  // Channel `ch` of agent `agent`'s observation at window (row, col).
  float Obs(int agent, int ch, int row, int col) const {
    const int m = buffers.window;
    return buffers.obs(agent)[size_t(ch) * m * m + size_t(row) * m + col];
  }
  Environment env;
  EnvBuffers buffers;
};

inline EnvConfig Config(std::vector<Pos> agents, std::vector<Pos> targets,
                        CollisionSystem collisions = CollisionSystem::kPriority,
                        OnTarget on_target = OnTarget::kNothing, int obs_radius = 2) {
  EnvConfig c;
  c.agents_xy = std::move(agents);
  for (Pos t : targets) c.targets_xy.push_back({t});
  c.collision_system = collisions;
  c.on_target = on_target;
  c.obs_radius = obs_radius;
  return c;
}

}  // namespace srmt::env::testing
