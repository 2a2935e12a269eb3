// A training run's folder, as the learner loop writes it: locked for the whole run (a second
// trainer would interleave checkpoints), config.yaml, options.json (the command's flags that a
// resume keeps), metrics.jsonl and metrics.csv (one line per update), curves/*.svg (at the end),
// final.safetensors and summary.json.
// Checkpoints go to its checkpoints/ (training_checkpoint.hpp).
#pragma once

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/checkpoint/run_lock.hpp"
#include "common/config/config.hpp"
#include "common/model/model.hpp"
#include "env_server/render/learning_curves.hpp"

namespace srmt::learner {

class RunFolder {
 public:
  // Creates and locks `dir` (CheckpointError when another run holds it). Empty: a run without
  // files, where every call below does nothing.
  explicit RunFolder(const std::string& dir);

  bool enabled() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }

  // Writes config.yaml, options.json (`command_flags`, unless null) and opens metrics.jsonl: a
  // new run starts it empty; a run resumed at `resumed_version` keeps its lines up to that
  // version (later ones were written after the checkpoint by a run that then died, and come
  // again) and appends.
  void Open(const config::Config& config, std::optional<int64_t> resumed_version,
            const nlohmann::json& command_flags = nullptr);
  // One line of metrics.jsonl and a row of metrics.csv (its numbers, nested keys joined with
  // '.', the columns of the run's first line), both flushed.
  void AppendMetrics(const nlohmann::json& line);
  // curves/<metric>.svg: the learning curves of metrics.jsonl (env_server/render).
  void WriteCurves() const;
  // final.safetensors, with the version and agent-steps in its metadata.
  void WriteFinalWeights(const model::SrmtModel<float>& model, int64_t version,
                         int64_t agent_steps);
  // summary.json, atomically.
  void WriteSummary(const nlohmann::json& summary) const;

 private:
  void AppendCsv(const env::MetricsLine& values);

  std::string dir_;
  std::optional<checkpoint::RunFolderLock> lock_;
  std::ofstream metrics_;
  std::ofstream csv_;
  std::vector<std::string> csv_columns_;  // empty until the first line names them
};

// summary.json of a run folder, written atomically (RunFolder::WriteSummary without the lock:
// for a caller that adds its own fields once the loop has returned).
void WriteRunSummary(const std::string& dir, const nlohmann::json& summary);

// <dir>/options.json as RunFolder::Open wrote it; null when there is none. Throws
// std::runtime_error naming the file when it does not parse.
nlohmann::json ReadCommandFlags(const std::string& dir);

// runs/<experiment>-<YYYYmmdd-HHMMSS>, local time (-2, -3, ... appended when that exists): the
// folder of a run started without --run-dir.
std::string DefaultRunDir(const std::string& experiment);

}  // namespace srmt::learner
