// Where a training run's files are. A training command (srmt_train, srmt_learner, with
// --run-dir) writes its run folder: config.yaml, options.json, metrics.jsonl, checkpoints/,
// final.safetensors, summary.json. The launchers put that folder one level down beside their
// logs: deploy/launch-local.sh in runs/<name>/train/, deploy/launch-fleet.sh and the Slurm job
// in runs/<name>/learner/. Every program that takes a run folder (srmt_train and srmt_learner
// --resume, srmt_eval --checkpoint, srmt_plot curves) accepts either, through TrainingRunDir.
#pragma once

#include <filesystem>
#include <string>

namespace srmt::checkpoint {

// `dir` itself when it holds a run folder's files; else its train/ or learner/ when that one
// does (in that order); else `dir` unchanged (the caller's own check then names it).
std::filesystem::path TrainingRunDir(const std::filesystem::path& dir);

// The weights a path names: a file as it is; a folder's run folder's final.safetensors.
// Throws std::runtime_error naming the path when a folder has no final weights.
std::filesystem::path FinalWeightsOf(const std::filesystem::path& path);

}  // namespace srmt::checkpoint
