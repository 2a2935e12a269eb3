// Training checkpoints: one folder per saved weights version under <run_dir>/checkpoints/,
// holding everything a run needs to continue (weights, optimiser and learner state, the
// in-process actors' states, the loop's counters, the resolved config), built under a temp
// name with a manifest written last and renamed into place, so that a crash at any moment
// leaves either a complete checkpoint or none.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/model/config.hpp"
#include "learner/trainer/ppo_learner.hpp"

namespace srmt::learner {

// The files of a checkpoint folder.
inline constexpr const char* kCheckpointWeightsFile = "weights.safetensors";  // srmt_eval loads it
inline constexpr const char* kCheckpointLearnerFile = "learner.bin";  // Adam, lr, rng, counters
inline constexpr const char* kCheckpointActorsFile = "actors.bin";    // optional
inline constexpr const char* kCheckpointStateFile = "state.json";     // the loop's progress
inline constexpr const char* kCheckpointConfigFile = "config.yaml";   // the resolved config
inline constexpr const char* kCheckpointManifestFile = "MANIFEST";    // written last

struct TrainingCheckpoint {
  model::ModelConfig model;
  PpoLearnerState learner;  // params included (stored in weights.safetensors)
  std::string config_yaml;  // the run's resolved config
  // The learner loop's counters, learning curve and episode window; opaque here.
  nlohmann::json progress = nlohmann::json::object();
  std::optional<std::string> actors;  // the in-process workers' states (opaque bytes)
};

// <run_dir>/checkpoints
std::filesystem::path CheckpointsDir(const std::filesystem::path& run_dir);
// "ckpt-000000042"
std::string CheckpointName(int64_t version);
// The version a complete checkpoint folder's name carries; nullopt for other names (temp
// folders of an interrupted write among them).
std::optional<int64_t> CheckpointVersion(const std::filesystem::path& dir);

// The run's complete checkpoint folders (by name), newest version first. Unverified.
std::vector<std::filesystem::path> ListCheckpoints(const std::filesystem::path& run_dir);

// Writes <run_dir>/checkpoints/ckpt-<version>/: the files into a temp folder (each fsynced),
// the manifest of their sizes and CRC-32Cs last, then one rename into place (an existing
// folder of the same version is swapped out atomically) and an fsync of the parent. Then
// keeps the newest `keep` checkpoints that verify (at least this one), deleting older ones,
// and any with a higher version (a continuation abandoned by resuming from an older
// checkpoint), and leftover temp folders; a damaged one within the kept range does not count
// and is renamed "damaged-ckpt-N". Returns the new folder. Throws CheckpointError on I/O errors.
std::filesystem::path WriteTrainingCheckpoint(const std::filesystem::path& run_dir,
                                              const TrainingCheckpoint& checkpoint, int keep);

// Verifies the manifest and every file it lists, then reads the folder. Throws
// CheckpointError naming the file and the problem (missing, truncated, checksum, format).
TrainingCheckpoint ReadTrainingCheckpoint(const std::filesystem::path& dir);

struct ResumePoint {
  std::filesystem::path run_dir;
  std::filesystem::path checkpoint_dir;
  TrainingCheckpoint checkpoint;
};

// `path` is a run folder (the newest checkpoint that verifies is taken; damaged ones are
// reported to `log`, naming the file and the problem, and skipped) or one checkpoint folder
// (which must verify). Throws CheckpointError when nothing loadable is there.
ResumePoint FindResumePoint(const std::filesystem::path& path, std::ostream* log);

// A learner's state less its params, in one byte form: a checkpoint's learner.bin and the
// data-parallel state message (which sends the params beside it). Decode throws
// checkpoint::CheckpointError naming `what` on bytes of another form or format.
std::string EncodeLearnerState(const PpoLearnerState& state);
PpoLearnerState DecodeLearnerState(const std::string& bytes, const std::string& what);

// Throws CheckpointError unless the checkpoint's model config equals `run_model`, naming the
// differing fields.
void CheckCheckpointModel(const TrainingCheckpoint& checkpoint, const model::ModelConfig& run_model,
                          const std::filesystem::path& dir);

}  // namespace srmt::learner
