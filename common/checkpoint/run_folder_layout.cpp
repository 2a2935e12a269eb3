#include "common/checkpoint/run_folder_layout.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <system_error>

namespace srmt::checkpoint {
namespace fs = std::filesystem;
namespace {

bool HoldsRun(const fs::path& dir) {
  std::error_code ec;
  for (const char* name : {"metrics.jsonl", "checkpoints", "final.safetensors", "config.yaml"}) {
    if (fs::exists(dir / name, ec)) return true;
  }
  return false;
}

}  // namespace

fs::path TrainingRunDir(const fs::path& dir) {
  if (HoldsRun(dir)) return dir;
  for (const char* sub : {"train", "learner"}) {
    if (HoldsRun(dir / sub)) return dir / sub;
  }
  return dir;
}

fs::path FinalWeightsOf(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;
  const fs::path run = TrainingRunDir(path);
  const fs::path weights = run / "final.safetensors";
  if (!fs::is_regular_file(weights, ec)) {
    throw std::runtime_error(fmt::format(
        "{}: no final.safetensors in this folder (nor in its train/ or learner/); give the "
        "weights file or a finished run folder",
        path.string()));
  }
  return weights;
}

}  // namespace srmt::checkpoint
