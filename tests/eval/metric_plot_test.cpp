// Metric plots draw one point per group and a band, and refuse what they cannot draw.
#include "env_server/render/metric_plot.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "count.hpp"

namespace srmt::env {
namespace {

using testing::Count;

std::vector<GroupResult> Groups() {
  std::vector<GroupResult> g(3);
  const double xs[] = {100, 3, 1000};  // unsorted on purpose
  for (int i = 0; i < 3; ++i) {
    g[i].group = "L=" + std::to_string(int(xs[i]));
    g[i].x = xs[i];
    g[i].csr = {0.2 * (i + 1), 0.05, 10};
    g[i].soc = {100.0 * (i + 1), 5.0, 10};
  }
  return g;
}

TEST(MetricPlot, OnePointPerGroupWithBand) {
  const std::string svg = RenderMetricPlot(Groups(), "csr", "CSR vs corridor length");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(Count(svg, "<circle"), 3u);
  EXPECT_EQ(Count(svg, "<polygon"), 1u);
  EXPECT_NE(svg.find("CSR vs corridor length"), std::string::npos);
  EXPECT_NE(svg.find("log scale"), std::string::npos);  // 3..1000 spans more than 30x
}

TEST(MetricPlot, LinearAxisForNarrowRanges) {
  auto g = Groups();
  g[0].x = 5;
  g[2].x = 8;
  EXPECT_EQ(RenderMetricPlot(g, "soc", "SoC").find("log scale"), std::string::npos);
}

TEST(MetricPlot, RejectsUnknownMetricAndEmptyInput) {
  EXPECT_THROW(RenderMetricPlot(Groups(), "speed", "x"), std::invalid_argument);
  EXPECT_THROW(RenderMetricPlot({}, "csr", "x"), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::env
