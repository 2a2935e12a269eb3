// RunFolder.
#include "learner/trainer/run_folder.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "common/checkpoint/atomic_file.hpp"
#include "common/config/config.hpp"
#include "common/config/loader.hpp"
#include "common/model/checkpoint.hpp"
#include "env_server/render/learning_curves.hpp"

namespace srmt::learner {
namespace {

// Keeps the lines of metrics.jsonl up to `version` (the first line past it, or one that does
// not parse, ends what is kept).
void TruncateMetrics(const std::filesystem::path& path, int64_t version) {
  std::ifstream in(path);
  if (!in) return;
  std::string kept, line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("version", int64_t(-1)) > version) break;
    kept += line + '\n';
  }
  in.close();
  checkpoint::WriteFileAtomic(path, kept);
}

}  // namespace

RunFolder::RunFolder(const std::string& dir) : dir_(dir) {
  if (enabled()) lock_.emplace(dir_);
}

void RunFolder::Open(const config::Config& config, std::optional<int64_t> resumed_version,
                     const nlohmann::json& command_flags) {
  if (!enabled()) return;
  const std::filesystem::path dir(dir_);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "config.yaml") << config::ToYaml(config);
  if (!command_flags.is_null()) {
    checkpoint::WriteFileAtomic(dir / "options.json", command_flags.dump(2) + "\n");
  }
  if (resumed_version) TruncateMetrics(dir / "metrics.jsonl", *resumed_version);
  metrics_.open(dir / "metrics.jsonl", resumed_version ? std::ios::app : std::ios::trunc);
  if (!metrics_) throw std::runtime_error("cannot write metrics.jsonl in " + dir_);
  // metrics.csv again from the lines kept, then appended to like metrics.jsonl.
  csv_.open(dir / "metrics.csv", std::ios::trunc);
  if (!csv_) throw std::runtime_error("cannot write metrics.csv in " + dir_);
  csv_columns_.clear();
  if (resumed_version) {
    for (const env::MetricsLine& line : env::ReadMetricsJsonl((dir / "metrics.jsonl").string(),
                                                              /*strict=*/false)) {
      AppendCsv(line);
    }
  }
}

void RunFolder::AppendCsv(const env::MetricsLine& values) {
  if (csv_columns_.empty()) {
    for (const auto& [name, v] : values) csv_columns_.push_back(name);
    for (size_t i = 0; i < csv_columns_.size(); ++i) csv_ << (i ? "," : "") << csv_columns_[i];
    csv_ << '\n';
  }
  for (size_t i = 0; i < csv_columns_.size(); ++i) {
    if (i) csv_ << ',';
    if (auto it = values.find(csv_columns_[i]); it != values.end()) {
      csv_ << fmt::format("{:.9g}", it->second);
    }
  }
  csv_ << '\n';
  csv_.flush();
}

void RunFolder::WriteCurves() const {
  if (!enabled()) return;
  env::RunCurves run;
  run.lines = env::ReadMetricsJsonl((std::filesystem::path(dir_) / "metrics.jsonl").string(),
                                    /*strict=*/false);
  if (!run.lines.empty()) {
    env::WriteLearningCurves(std::span<const env::RunCurves>(&run, 1),
                             (std::filesystem::path(dir_) / "curves").string());
  }
}

void RunFolder::AppendMetrics(const nlohmann::json& line) {
  if (!metrics_.is_open()) return;
  metrics_ << line.dump() << '\n';
  metrics_.flush();
  AppendCsv(env::FlattenMetrics(line));
}

void RunFolder::WriteFinalWeights(const model::SrmtModel<float>& model, int64_t version,
                                  int64_t agent_steps) {
  if (!enabled()) return;
  model::SaveCheckpoint(
      model, (std::filesystem::path(dir_) / "final.safetensors").string(),
      {{"weights_version", std::to_string(version)}, {"agent_steps", std::to_string(agent_steps)}});
}

void RunFolder::WriteSummary(const nlohmann::json& summary) const {
  if (enabled()) WriteRunSummary(dir_, summary);
}

void WriteRunSummary(const std::string& dir, const nlohmann::json& summary) {
  checkpoint::WriteFileAtomic(std::filesystem::path(dir) / "summary.json", summary.dump(2) + "\n");
}

nlohmann::json ReadCommandFlags(const std::string& dir) {
  const std::filesystem::path path = std::filesystem::path(dir) / "options.json";
  std::ifstream in(path);
  if (!in) return nullptr;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw std::runtime_error(path.string() + ": not a JSON object of flags");
  }
  return j;
}

std::string DefaultRunDir(const std::string& experiment) {
  // --experiment as much as experiment.name: the folder must stay inside runs/.
  if (const std::string why = config::BadExperimentName(experiment); !why.empty()) {
    throw std::invalid_argument("experiment name: " + why);
  }
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  const std::string stamp = fmt::format("{:%Y%m%d-%H%M%S}", fmt::localtime(now));
  std::string dir = fmt::format("runs/{}-{}", experiment, stamp);
  for (int k = 2; std::filesystem::exists(dir); ++k) {
    dir = fmt::format("runs/{}-{}-{}", experiment, stamp, k);
  }
  return dir;
}

}  // namespace srmt::learner
