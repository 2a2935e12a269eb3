// Plain BFS vs GraphBLAS BFS per distance field, and plain vs GraphBLAS components, on a 65x65
// learn-to-follow maze; prints the GraphBLAS / plain time ratios.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "env_server/map/components.hpp"
#include "env_server/map/distance.hpp"
#include "env_server/map/map_graph.hpp"
#include "env_server/map/map_registry.hpp"

namespace srmt::env {
namespace {

struct Maze {
  Grid grid;
  std::vector<Pos> goals;  // free cells spread over the map
};

const Maze& TrainingMaze() {
  static const Maze maze = [] {
    const MapRegistry maps =
        MapRegistry::FromFile(std::string(SRMT_DATA_DIR) + "/learn-to-follow/training-maps.yaml");
    Maze m{maps.Get(maps.Names().front()), {}};
    for (int i = 0; i < m.grid.size(); i += 97) {
      if (m.grid.IsFree(m.grid.At(i))) m.goals.push_back(m.grid.At(i));
    }
    return m;
  }();
  return maze;
}

void BM_PlainBfs(benchmark::State& state) {
  const Maze& m = TrainingMaze();
  size_t k = 0;
  for (auto _ : state) {
    DistanceField field(m.grid, m.goals[k++ % m.goals.size()]);
    benchmark::DoNotOptimize(field.values().data());
  }
}

void BM_GraphBlasBfs(benchmark::State& state) {
  const Maze& m = TrainingMaze();
  const MapGraph graph(m.grid);
  size_t k = 0;
  for (auto _ : state) {
    std::vector<int32_t> dist = graph.Distances(m.goals[k++ % m.goals.size()]);
    benchmark::DoNotOptimize(dist.data());
  }
}

void BM_PlainComponents(benchmark::State& state) {
  const Maze& m = TrainingMaze();
  for (auto _ : state) {
    Components c(m.grid);
    benchmark::DoNotOptimize(c.labels().data());
  }
}

void BM_GraphBlasComponents(benchmark::State& state) {
  const Maze& m = TrainingMaze();
  const MapGraph graph(m.grid);
  for (auto _ : state) {
    Components c = graph.ConnectedComponents();
    benchmark::DoNotOptimize(c.labels().data());
  }
}

// Building the graph is paid once per map; shown so the oracle's full cost is visible.
void BM_GraphBlasBuild(benchmark::State& state) {
  const Maze& m = TrainingMaze();
  for (auto _ : state) {
    MapGraph graph(m.grid);
    benchmark::DoNotOptimize(graph.adjacency());
  }
}

BENCHMARK(BM_PlainBfs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GraphBlasBfs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlainComponents)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GraphBlasComponents)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GraphBlasBuild)->Unit(benchmark::kMicrosecond);

// Console output plus the per-iteration real time of each benchmark, for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // Colour only on a terminal, so logs stay plain text.
  RatioReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_Defaults : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration && run.iterations > 0) {
        seconds_[run.benchmark_name()] = run.real_accumulated_time / double(run.iterations);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatio(const char* what, const std::string& graphblas, const std::string& plain) {
    if (!seconds_.count(graphblas) || !seconds_.count(plain)) return;
    std::printf("%s: GraphBLAS / plain = %.1fx (%.1f us vs %.1f us)\n", what,
                seconds_[graphblas] / seconds_[plain], seconds_[graphblas] * 1e6,
                seconds_[plain] * 1e6);
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace
}  // namespace srmt::env

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const srmt::env::Maze& m = srmt::env::TrainingMaze();
  std::printf("map: learn-to-follow training maze %dx%d, %zu goals\n", m.grid.rows(), m.grid.cols(),
              m.goals.size());
  srmt::env::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatio("distance field (BFS)", "BM_GraphBlasBfs", "BM_PlainBfs");
  reporter.PrintRatio("connected components", "BM_GraphBlasComponents", "BM_PlainComponents");
  benchmark::Shutdown();
  return 0;
}
