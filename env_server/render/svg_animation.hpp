// POGEMA-style SVG animation of an episode: obstacles, agents, their goals and paths.
#pragma once

#include <string>

#include "env_server/render/episode_record.hpp"

namespace srmt::env {

struct SvgOptions {
  double seconds_per_step = 0.3;  // animation speed
  bool draw_paths = true;         // trail of visited cells per agent
  bool draw_view = false;         // each agent's observation window
  int max_agents_with_paths = 64;
};

// A self-contained SVG document using SMIL <animate> elements, playable in any browser.
std::string RenderSvg(const EpisodeRecord& record, const SvgOptions& options = {});

}  // namespace srmt::env
