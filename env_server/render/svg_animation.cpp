// SVG animation writer. Cells are 10x10 units; row 0 at the top as in POGEMA's renderer.
#include "env_server/render/svg_animation.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace srmt::env {
namespace {

constexpr int kCell = 10;

// A palette of distinguishable colours (POGEMA draws agents in distinct colours too).
const char* AgentColor(size_t i) {
  static const char* kPalette[] = {"#c1433c", "#3c8dc1", "#5fb33f", "#e39a2c", "#8f5cc2",
                                   "#2cb5a8", "#d45db0", "#7a7a2c", "#4a5fd1", "#b36b3f"};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

double Cx(Pos p) { return p.c * kCell + kCell / 2.0; }
double Cy(Pos p) { return p.r * kCell + kCell / 2.0; }

// values="a;b;c" with discrete timing, one value per frame.
template <typename F>
std::string Values(size_t frames, F value_of) {
  std::string s;
  for (size_t t = 0; t < frames; ++t) {
    if (t > 0) s.push_back(';');
    s += value_of(t);
  }
  return s;
}

}  // namespace

std::string RenderSvg(const EpisodeRecord& record, const SvgOptions& options) {
  const Grid& g = record.grid;
  if (g.size() == 0) throw std::invalid_argument("render: empty grid");
  if (record.frames.empty()) throw std::invalid_argument("render: episode has no frames");
  const size_t num_agents = record.frames[0].positions.size();
  for (size_t t = 0; t < record.frames.size(); ++t) {
    const auto& f = record.frames[t];
    if (f.positions.size() != num_agents || f.targets.size() != num_agents ||
        f.active.size() != num_agents) {
      throw std::invalid_argument(fmt::format("render: frame {} has inconsistent agent count", t));
    }
  }
  const size_t frames = record.frames.size();
  const double dur = std::max(1.0, double(frames) * options.seconds_per_step);
  const std::string timing =
      fmt::format(R"(dur="{:.2f}s" repeatCount="indefinite" calcMode="discrete")", dur);

  std::string out;
  out += fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}">)"
      "\n",
      g.cols() * kCell * 2, g.rows() * kCell * 2, g.cols() * kCell, g.rows() * kCell);
  out += fmt::format(R"(<rect width="{}" height="{}" fill="#ffffff"/>)"
                     "\n",
                     g.cols() * kCell, g.rows() * kCell);
  // Obstacles: one rect per horizontal run keeps large maps small.
  out += R"(<g fill="#84a1ae">)";
  for (int r = 0; r < g.rows(); ++r) {
    for (int c = 0; c < g.cols();) {
      if (!g.IsObstacle({r, c})) {
        ++c;
        continue;
      }
      int c0 = c;
      while (c < g.cols() && g.IsObstacle({r, c})) ++c;
      out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}"/>)", c0 * kCell, r * kCell,
                         (c - c0) * kCell, kCell);
    }
  }
  out += "</g>\n";

  for (size_t a = 0; a < num_agents; ++a) {
    const char* color = AgentColor(a);
    // Path: the cells the agent has visited, as a polyline revealed over time.
    if (options.draw_paths && int(a) < options.max_agents_with_paths) {
      std::string pts;
      for (size_t t = 0; t < frames; ++t) {
        if (!record.frames[t].active[a]) break;
        pts += fmt::format("{:.1f},{:.1f} ", Cx(record.frames[t].positions[a]),
                           Cy(record.frames[t].positions[a]));
      }
      out += fmt::format(
          R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="1" stroke-opacity="0.35"/>)"
          "\n",
          pts, color);
    }
    // Per-frame values of one attribute as a discrete <animate>.
    auto animate = [&](const char* attribute, auto value_of) {
      out += fmt::format(R"(<animate attributeName="{}" values="{}" {}/>)", attribute,
                         Values(frames, value_of), timing);
    };
    // A circle that follows `cell_of(t)` and hides while the agent is inactive.
    auto moving_circle = [&](const std::string& open_tag, auto cell_of) {
      out += open_tag;
      animate("cx", [&](size_t t) { return fmt::format("{:.1f}", Cx(cell_of(t))); });
      animate("cy", [&](size_t t) { return fmt::format("{:.1f}", Cy(cell_of(t))); });
      animate("visibility", [&](size_t t) {
        return std::string(record.frames[t].active[a] ? "visible" : "hidden");
      });
      out += "</circle>\n";
    };
    auto target_of = [&](size_t t) { return record.frames[t].targets[a]; };
    auto position_of = [&](size_t t) { return record.frames[t].positions[a]; };
    // Goal: a hollow circle following the agent's current target.
    moving_circle(
        fmt::format(
            R"(<circle r="3.2" fill="none" stroke="{}" stroke-width="1.5" cx="{:.1f}" cy="{:.1f}">)",
            color, Cx(target_of(0)), Cy(target_of(0))),
        target_of);
    if (options.draw_view && record.obs_radius > 0) {
      const int r = record.obs_radius;
      out += fmt::format(
          R"(<rect width="{}" height="{}" fill="{}" fill-opacity="0.08" stroke="{}" stroke-opacity="0.3">)",
          (2 * r + 1) * kCell, (2 * r + 1) * kCell, color, color);
      animate("x", [&](size_t t) { return std::to_string((position_of(t).c - r) * kCell); });
      animate("y", [&](size_t t) { return std::to_string((position_of(t).r - r) * kCell); });
      out += "</rect>\n";
    }
    // Agent: a solid circle.
    moving_circle(fmt::format(R"(<circle r="3.8" fill="{}" cx="{:.1f}" cy="{:.1f}">)", color,
                              Cx(position_of(0)), Cy(position_of(0))),
                  position_of);
  }
  out += fmt::format(R"(<text x="1" y="{}" font-size="4" fill="#333">{} agents, {} steps</text>)",
                     g.rows() * kCell - 1, num_agents, frames - 1);
  out += "\n</svg>\n";
  return out;
}

}  // namespace srmt::env
