// The line chart behind every plot: round ticks with short labels, a legend naming each series,
// the axis chosen to fit, gaps for NaN, and a refusal of what cannot be drawn.
#include "env_server/render/line_chart.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "count.hpp"
#include "env_server/render/learning_curves.hpp"

namespace srmt::env {
namespace {

using testing::Count;

TEST(LineChart, TickLabelsAreShort) {
  EXPECT_EQ(TickLabel(0), "0");
  EXPECT_EQ(TickLabel(3), "3");
  EXPECT_EQ(TickLabel(250), "250");
  EXPECT_EQ(TickLabel(3170), "3170");
  EXPECT_EQ(TickLabel(15000), "15k");
  EXPECT_EQ(TickLabel(1200000), "1.2M");
  EXPECT_EQ(TickLabel(0.05), "0.05");
  EXPECT_EQ(TickLabel(-0.25), "-0.25");
}

TEST(LineChart, TicksAreRound) {
  EXPECT_EQ(Ticks(0, 1, false), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(Ticks(0, 2e7, false), (std::vector<double>{0, 5e6, 1e7, 1.5e7, 2e7}));
  EXPECT_EQ(Ticks(3, 1000, true), (std::vector<double>{5, 10, 20, 50, 100, 200, 500, 1000}));
  EXPECT_EQ(Ticks(1e-5, 1e2, true).size(), 8u);  // one per decade when there are many
}

TEST(LineChart, LegendAxisTitlesAndAxisChoice) {
  std::vector<ChartSeries> s(2);
  s[0].label = "SRMT";
  s[1].label = "shortest-path";
  s[1].dashed = true;
  for (double L : {3.0, 10.0, 100.0, 1000.0}) {
    s[0].x.push_back(L);
    s[0].y.push_back(3 * L);
    s[1].x.push_back(L);
    s[1].y.push_back(3 * L + 1);
  }
  ChartOptions o;
  o.title = "SoC";
  o.x_label = "corridor length L";
  o.y_label = "SoC";
  o.y_axis = ChartAxis::kAuto;
  const std::string svg = RenderLineChart(s, o);
  EXPECT_NE(svg.find(">SRMT</text>"), std::string::npos);
  EXPECT_NE(svg.find(">shortest-path</text>"), std::string::npos);
  EXPECT_NE(svg.find("corridor length L (log scale)"), std::string::npos);
  EXPECT_NE(svg.find("SoC (log scale)"), std::string::npos);  // 9..3001: log-log, a line
  EXPECT_EQ(Count(svg, "stroke-dasharray"), 2u);              // the baseline and its key
  EXPECT_EQ(Count(svg, "<polyline"), 2u);
  // A narrow range stays linear; a gap (NaN) is skipped.
  std::vector<ChartSeries> one(1);
  one[0].x = {1, 2, 3};
  one[0].y = {0.5, NAN, 0.7};
  const std::string lin = RenderLineChart(one, o);
  EXPECT_EQ(lin.find("log scale"), std::string::npos);
  EXPECT_EQ(Count(lin, "<circle"), 2u);
  EXPECT_EQ(Count(lin, "<polyline"), 1u);  // one line, through the gap
}

TEST(LineChart, RefusesWhatItCannotDraw) {
  std::vector<ChartSeries> none(1);
  none[0].x = {1};
  none[0].y = {NAN};
  EXPECT_THROW(RenderLineChart(none, {}), std::invalid_argument);
  std::vector<ChartSeries> ragged(1);
  ragged[0].x = {1, 2};
  ragged[0].y = {1};
  EXPECT_THROW(RenderLineChart(ragged, {}), std::invalid_argument);
}

TEST(LearningCurves, RunsOverlaidWithLegend) {
  std::vector<RunCurves> runs = {{"seed 42", {}}, {"seed 43", {}}};
  for (int k = 0; k < 5; ++k) {
    runs[0].lines.push_back({{"agent_steps", 1000.0 * k}, {"csr", 0.2 * k}});
    runs[1].lines.push_back({{"agent_steps", 1000.0 * k}, {"csr", 0.1 * k}});
  }
  const std::string svg = RenderLearningCurve(runs, "csr", "CSR");
  EXPECT_NE(svg.find(">seed 43</text>"), std::string::npos);
  EXPECT_NE(svg.find("CSR (training episodes)"), std::string::npos);
  EXPECT_NE(svg.find(">agent-steps</text>"), std::string::npos);
  EXPECT_THROW(RenderLearningCurve(runs, "kl", "KL"), std::invalid_argument);
}

// CSR is the learner's mean over its episode window: an update whose window held under
// kMinEpisodesPerPoint episodes is not drawn (one episode made the curve jump to 1.0), nor one
// with no episode (null in metrics.jsonl, so no value); the chart says over what it averages.
// Other metrics keep every update.
TEST(LearningCurves, EpisodeMetricsOnlyWhereTheWindowHoldsEnough) {
  std::vector<RunCurves> runs = {{"run", {}}};
  for (double n : {0.0, 1.0, 5.0, 19.0, 20.0, 150.0, 200.0}) {
    MetricsLine line = {{"agent_steps", 1000.0 * n}, {"loss", 0.5}, {"episodes_in_window", n},
                        {"episode_window", 200.0}};
    if (n > 0) line["csr"] = n == 1.0 ? 1.0 : 0.4;  // null (absent) with no episode
    runs[0].lines.push_back(line);
  }
  const std::string csr = RenderLearningCurve(runs, "csr", "CSR");
  EXPECT_EQ(Count(csr, "<circle"), 3u);  // the windows of 20, 150 and 200 episodes
  EXPECT_NE(csr.find("mean of the last 200 episodes; windows under 20 not drawn"),
            std::string::npos);
  const std::string loss = RenderLearningCurve(runs, "loss", "loss");
  EXPECT_EQ(Count(loss, "<circle"), 7u);
  EXPECT_EQ(loss.find("mean of the last"), std::string::npos);
}

}  // namespace
}  // namespace srmt::env
