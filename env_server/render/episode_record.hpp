// What an episode looked like, step by step: enough to draw it or compare it with another run.
#pragma once

#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

struct EpisodeFrame {
  std::vector<Pos> positions;  // per agent, on the unpadded map
  std::vector<Pos> targets;    // per agent, its current goal
  std::vector<bool> active;    // inactive agents (finished under on_target=finish) are hidden
};

struct EpisodeRecord {
  Grid grid;
  int obs_radius = 0;                // drawn as each agent's field of view when > 0
  std::vector<EpisodeFrame> frames;  // frames[0] after reset, then one per step
};

}  // namespace srmt::env
