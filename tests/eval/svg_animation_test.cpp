// The SVG animation draws every obstacle run, agent and goal with one value per frame.
#include "env_server/render/svg_animation.hpp"

#include <gtest/gtest.h>

#include <string>

#include "count.hpp"

namespace srmt::env {
namespace {

using testing::Count;

EpisodeRecord TwoAgents() {
  EpisodeRecord rec;
  rec.grid = Grid::FromString("...\n.#.\n...");
  rec.frames.push_back({{{0, 0}, {2, 2}}, {{2, 2}, {0, 0}}, {true, true}});
  rec.frames.push_back({{{0, 1}, {2, 1}}, {{2, 2}, {0, 0}}, {true, true}});
  rec.frames.push_back({{{0, 2}, {2, 0}}, {{2, 2}, {0, 0}}, {true, false}});
  return rec;
}

TEST(SvgAnimation, DrawsAgentsGoalsAndObstacles) {
  const std::string svg = RenderSvg(TwoAgents());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // One obstacle cell, drawn as one rect inside the obstacle group (plus the background rect).
  EXPECT_EQ(Count(svg, "<rect"), 2u);
  // Two agents and two goals.
  EXPECT_EQ(Count(svg, "<circle"), 4u);
  // Agent 0's x positions per frame: columns 0, 1, 2 -> 5, 15, 25.
  EXPECT_NE(svg.find(R"(values="5.0;15.0;25.0")"), std::string::npos);
  // Agent 1 disappears in the last frame.
  EXPECT_NE(svg.find(R"(values="visible;visible;hidden")"), std::string::npos);
}

TEST(SvgAnimation, RejectsInconsistentFrames) {
  EpisodeRecord rec = TwoAgents();
  rec.frames[1].positions.pop_back();
  EXPECT_THROW(RenderSvg(rec), std::invalid_argument);
  rec.frames.clear();
  EXPECT_THROW(RenderSvg(rec), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::env
