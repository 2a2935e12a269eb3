// The POGEMA benchmark's LMAPF suite end to end: a policy on each set, its per-instance results
// in the published layout, throughput and runtime tables next to the published methods on the
// same instances, and the six high-level metrics as a table and a radar chart.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "env_server/benchmark/six_metrics.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

struct LmapfSet {
  std::string id;      // "01-random": the results folder's name
  std::string config;  // "01-random-lmapf.yaml"
  std::string title;   // "Random"
  bool one_shot;       // 06-pathfinding: one agent, MAPF (on_target nothing)
};

// Random, Mazes, Warehouse, MovingAI, Puzzles, Pathfinding.
const std::vector<LmapfSet>& LmapfSets();
// By id ("02-mazes"), short id ("mazes") or title ("Mazes"); throws std::invalid_argument
// listing the names otherwise.
const LmapfSet& FindLmapfSet(const std::string& name);

struct LmapfSuiteOptions {
  std::vector<std::string> sets;  // names for FindLmapfSet; empty: all six
  int limit = 0;                  // at most this many instances per agent count (0: all)
  int num_threads = 2;
  std::filesystem::path data_dir;  // the folder holding pogema-benchmark/
  // <out_dir>/<set id>/<method>.json per set; tables-<method>.txt over every set with the
  // method's results in <out_dir> (sets run one at a time add up); six-metrics.{txt,json,svg}.
  // Results of other methods already in <out_dir> join the six-metric table (run several
  // methods into one folder to compare them).
  std::filesystem::path out_dir;
  std::string method;  // our method's name: the JSON's "algorithm" and the tables' column
};

// Runs `factory` on every instance of each chosen set (`adjust` may change each instance first,
// e.g. the observation a model needs), writes the files and prints the tables to `os`.
// Returns the six metrics of every method compared.
SixMetrics RunLmapfSuite(const LmapfSuiteOptions& options, const EpisodePolicyFactory& factory,
                         const std::function<void(EvalInstance&)>& adjust, std::ostream& os);

// The six metrics of every method with results in `out_dir` and the published ones, written
// there (six-metrics.txt, .json, .svg) and printed, and each of our methods' tables-<method>.txt
// written again; no episodes run.
SixMetrics SummarizeLmapfResults(const std::filesystem::path& data_dir,
                                 const std::filesystem::path& out_dir, std::ostream& os);

}  // namespace srmt::env
