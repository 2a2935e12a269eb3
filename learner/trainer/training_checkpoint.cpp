// Training checkpoint folders: write (temp folder, manifest last, rename, fsync), prune,
// verify, read, and the choice of the checkpoint a resumed run continues from.
#include "learner/trainer/training_checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/byte_io.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/checksummed_file.hpp"
#include "common/checkpoint/manifest.hpp"
#include "common/checkpoint/run_folder_layout.hpp"
#include "common/model/checkpoint.hpp"
#include "common/util/json_input.hpp"

namespace srmt::learner {
namespace fs = std::filesystem;
using checkpoint::CheckpointError;

namespace {

constexpr const char* kStateFormat = "srmt-fleet/training-state-v1";
constexpr uint32_t kLearnerFormat = 1;
constexpr const char* kCheckpointPrefix = "ckpt-";
constexpr const char* kTempPrefix = ".tmp-ckpt-";
constexpr const char* kOldPrefix = ".old-ckpt-";

[[noreturn]] void FailErrno(const fs::path& path, const char* what, int err) {
  throw CheckpointError(fmt::format("{}: {}: {}", path.string(), what, std::strerror(err)));
}

void FsyncDir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) FailErrno(dir, "cannot open folder to fsync", errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    FailErrno(dir, "fsync of folder failed", err);
  }
  ::close(fd);
}

void RemoveTree(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);  // best effort: a leftover is ignored by readers and retried later
}

// Renames `from` to `to`; an existing `to` is exchanged atomically and then deleted.
void RenameIntoPlace(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) == 0) return;
  const int err = errno;
  if (err != EEXIST && err != ENOTEMPTY)
    FailErrno(to, "cannot rename the checkpoint into place", err);
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) != 0)
    FailErrno(to, "cannot replace the checkpoint of the same version", errno);
  RemoveTree(from);  // now the old folder
}

}  // namespace

std::string EncodeLearnerState(const PpoLearnerState& s) {
  checkpoint::ByteWriter w;
  w.PutTag("PPOL");
  w.Put<uint32_t>(kLearnerFormat);
  w.PutVector(s.adam_m);
  w.PutVector(s.adam_v);
  w.Put(s.adam_step);
  w.PutString(s.scheduler.dump());
  w.Put(s.returns_normalizer.mean);
  w.Put(s.returns_normalizer.var);
  w.Put(s.returns_normalizer.count);
  w.PutString(s.rng);
  w.Put(s.version);
  w.Put(s.dropped_chunks);
  w.Put(s.dropped_samples);
  w.Put(s.held_chunks);
  w.Put(s.held_samples);
  return w.Take();
}

PpoLearnerState DecodeLearnerState(const std::string& bytes, const std::string& what) {
  checkpoint::ByteReader r(bytes, what);
  r.ExpectTag("PPOL");
  const uint32_t format = r.Get<uint32_t>();
  if (format != kLearnerFormat) {
    throw CheckpointError(fmt::format("{}: learner state format {}, this build reads {}", what,
                                      format, kLearnerFormat));
  }
  PpoLearnerState s;
  s.adam_m = r.GetVector<float>();
  s.adam_v = r.GetVector<float>();
  s.adam_step = r.Get<int64_t>();
  try {
    s.scheduler = nlohmann::json::parse(r.GetString());
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(what + ": malformed scheduler state: " + e.what());
  }
  s.returns_normalizer.mean = r.Get<double>();
  s.returns_normalizer.var = r.Get<double>();
  s.returns_normalizer.count = r.Get<double>();
  s.rng = r.GetString();
  s.version = r.Get<int64_t>();
  s.dropped_chunks = r.Get<int64_t>();
  s.dropped_samples = r.Get<int64_t>();
  s.held_chunks = r.Get<int64_t>();
  s.held_samples = r.Get<int64_t>();
  r.ExpectEnd();
  return s;
}

fs::path CheckpointsDir(const fs::path& run_dir) { return run_dir / "checkpoints"; }

std::string CheckpointName(int64_t version) {
  return fmt::format("{}{:09}", kCheckpointPrefix, version);
}

std::optional<int64_t> CheckpointVersion(const fs::path& dir) {
  const std::string name = dir.filename().string();
  const std::string prefix = kCheckpointPrefix;
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0)
    return std::nullopt;
  int64_t v = 0;
  for (size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9' || v > (INT64_MAX - 9) / 10) return std::nullopt;
    v = v * 10 + (name[i] - '0');
  }
  return v;
}

std::vector<fs::path> ListCheckpoints(const fs::path& run_dir) {
  std::vector<std::pair<int64_t, fs::path>> found;
  std::error_code ec;
  const fs::path dir = CheckpointsDir(run_dir);
  if (!fs::is_directory(dir, ec)) return {};
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto v = CheckpointVersion(e.path());
    if (v && e.is_directory(ec)) found.emplace_back(*v, e.path());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a > b; });
  std::vector<fs::path> out;
  for (auto& [v, p] : found) out.push_back(std::move(p));
  return out;
}

fs::path WriteTrainingCheckpoint(const fs::path& run_dir, const TrainingCheckpoint& ck, int keep) {
  const fs::path parent = CheckpointsDir(run_dir);
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) FailErrno(parent, "cannot create the checkpoints folder", ec.value());
  // Leftovers of an interrupted write (one learner per run folder, so none is in progress).
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with(kTempPrefix) || name.starts_with(kOldPrefix)) RemoveTree(e.path());
  }
  static std::atomic<int> counter{0};
  const int64_t version = ck.learner.version;
  const fs::path tmp =
      parent / fmt::format("{}{:09}-{}-{}", kTempPrefix, version, ::getpid(), counter.fetch_add(1));
  const fs::path final_dir = parent / CheckpointName(version);
  fs::create_directory(tmp, ec);
  if (ec) FailErrno(tmp, "cannot create the temp checkpoint folder", ec.value());
  try {
    {
      model::SrmtModel<float> model(ck.model);
      if (ck.learner.params.size() != model.params().size()) {
        throw CheckpointError(
            fmt::format("checkpoint of version {}: {} parameters, the model has {}", version,
                        ck.learner.params.size(), model.params().size()));
      }
      std::copy(ck.learner.params.begin(), ck.learner.params.end(), model.params().begin());
      model::SaveCheckpoint(model, (tmp / kCheckpointWeightsFile).string(),
                            {{"weights_version", std::to_string(version)}});
    }
    checkpoint::WriteChecksummedFile(tmp / kCheckpointLearnerFile, EncodeLearnerState(ck.learner));
    if (ck.actors) checkpoint::WriteChecksummedFile(tmp / kCheckpointActorsFile, *ck.actors);
    const nlohmann::json state = {{"format", kStateFormat},
                                  {"version", version},
                                  {"model", nlohmann::json::parse(ck.model.ToJson())},
                                  {"has_actors", ck.actors.has_value()},
                                  {"progress", ck.progress}};
    checkpoint::WriteFileAtomic(tmp / kCheckpointStateFile, state.dump(1) + "\n");
    checkpoint::WriteFileAtomic(tmp / kCheckpointConfigFile, ck.config_yaml);
    std::vector<checkpoint::FileDigest> digests;
    for (const char* f : {kCheckpointWeightsFile, kCheckpointLearnerFile, kCheckpointActorsFile,
                          kCheckpointStateFile, kCheckpointConfigFile}) {
      if (fs::exists(tmp / f)) digests.push_back(checkpoint::DigestFile(tmp / f));
    }
    // The manifest last: its presence means every file it lists is complete.
    checkpoint::WriteManifest(tmp / kCheckpointManifestFile, digests);
    FsyncDir(tmp);
    RenameIntoPlace(tmp, final_dir);
    FsyncDir(parent);
  } catch (...) {
    RemoveTree(tmp);
    throw;
  }
  // Only now that the new checkpoint is complete: drop the ones beyond `keep` and any of a
  // higher version (history abandoned by a resume from an older checkpoint).
  // Only checkpoints that verify count as kept: a damaged one is set aside as
  // "damaged-ckpt-N" (never resumed from, never counted, not deleted).
  int kept = 0;
  for (const fs::path& p : ListCheckpoints(run_dir)) {
    const int64_t v = *CheckpointVersion(p);
    if (v == version) continue;
    if (v < version && kept + 1 < std::max(1, keep)) {
      try {
        checkpoint::VerifyManifest(p / kCheckpointManifestFile);
        ++kept;
        continue;
      } catch (const CheckpointError&) {
        std::error_code rename_ec;
        fs::rename(p, parent / ("damaged-" + p.filename().string()), rename_ec);
        if (!rename_ec) continue;
      }
    }
    RemoveTree(p);
  }
  return final_dir;
}

TrainingCheckpoint ReadTrainingCheckpoint(const fs::path& dir) {
  const std::vector<checkpoint::FileDigest> files =
      checkpoint::VerifyManifest(dir / kCheckpointManifestFile);
  auto listed = [&](const char* name) {
    return std::any_of(files.begin(), files.end(),
                       [&](const checkpoint::FileDigest& f) { return f.name == name; });
  };
  for (const char* f : {kCheckpointWeightsFile, kCheckpointLearnerFile, kCheckpointStateFile,
                        kCheckpointConfigFile}) {
    if (!listed(f)) {
      throw CheckpointError(fmt::format("{}: the manifest does not list {}",
                                        (dir / kCheckpointManifestFile).string(), f));
    }
  }
  TrainingCheckpoint ck;
  const fs::path state_path = dir / kCheckpointStateFile;
  nlohmann::json state;
  try {
    state = util::ParseJson(checkpoint::ReadFile(state_path), state_path.string());
    if (state.at("format").get<std::string>() != kStateFormat) {
      throw CheckpointError(fmt::format("{}: format '{}', this build reads '{}'",
                                        state_path.string(), state.at("format").get<std::string>(),
                                        kStateFormat));
    }
    ck.model = model::ModelConfig::FromJson(state.at("model").dump());
    ck.progress = state.at("progress");
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(state_path.string() + ": malformed training state: " + e.what());
  }
  const fs::path learner_path = dir / kCheckpointLearnerFile;
  ck.learner =
      DecodeLearnerState(checkpoint::ReadChecksummedFile(learner_path), learner_path.string());
  if (ck.learner.version != state.value("version", int64_t(-1))) {
    throw CheckpointError(fmt::format("{}: version {}, {} says {}", learner_path.string(),
                                      ck.learner.version, state_path.string(),
                                      state.value("version", int64_t(-1))));
  }
  const fs::path weights_path = dir / kCheckpointWeightsFile;
  try {
    model::SrmtModel<float> model = model::LoadCheckpoint<float>(weights_path.string());
    if (model.config().ToJson() != ck.model.ToJson()) {
      throw CheckpointError(fmt::format("{}: its model config {} differs from {}'s {}",
                                        weights_path.string(), model.config().ToJson(),
                                        state_path.string(), ck.model.ToJson()));
    }
    ck.learner.params = model.params();
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(weights_path.string() + ": " + e.what());
  }
  if (ck.learner.adam_m.size() != ck.learner.params.size() ||
      ck.learner.adam_v.size() != ck.learner.params.size()) {
    throw CheckpointError(fmt::format("{}: Adam moments of {} and {} values for {} parameters",
                                      learner_path.string(), ck.learner.adam_m.size(),
                                      ck.learner.adam_v.size(), ck.learner.params.size()));
  }
  ck.config_yaml = checkpoint::ReadFile(dir / kCheckpointConfigFile);
  if (state.value("has_actors", false)) {
    if (!listed(kCheckpointActorsFile)) {
      throw CheckpointError(fmt::format("{}: the manifest does not list {}",
                                        (dir / kCheckpointManifestFile).string(),
                                        kCheckpointActorsFile));
    }
    ck.actors = checkpoint::ReadChecksummedFile(dir / kCheckpointActorsFile);
  }
  return ck;
}

ResumePoint FindResumePoint(const fs::path& given, std::ostream* log) {
  std::error_code ec;
  if (!fs::is_directory(given, ec))
    throw CheckpointError(given.string() + ": no such run or checkpoint folder");
  if (CheckpointVersion(given) || fs::exists(given / kCheckpointManifestFile, ec)) {
    const fs::path& path = given;
    ResumePoint rp;
    rp.checkpoint_dir = path;
    rp.run_dir = path.parent_path().parent_path();
    rp.checkpoint = ReadTrainingCheckpoint(path);
    return rp;
  }
  // A launcher's folder (runs/<name>/ with train/ or learner/ in it) names its run folder.
  const fs::path path = checkpoint::TrainingRunDir(given);
  const std::vector<fs::path> all = ListCheckpoints(path);
  if (log) {
    for (const auto& e : fs::directory_iterator(CheckpointsDir(path), ec)) {
      if (CheckpointVersion(e.path()) && !e.is_directory(ec)) {
        *log << "ignoring " << e.path().string() << ": not a checkpoint folder\n";
      }
    }
  }
  if (all.empty())
    throw CheckpointError(CheckpointsDir(path).string() + ": no checkpoints to resume from");
  for (const fs::path& dir : all) {
    try {
      ResumePoint rp;
      rp.checkpoint_dir = dir;
      rp.run_dir = path;
      rp.checkpoint = ReadTrainingCheckpoint(dir);
      return rp;
    } catch (const CheckpointError& e) {
      if (log) *log << "skipping damaged checkpoint " << dir.string() << ": " << e.what() << "\n";
    }
  }
  throw CheckpointError(fmt::format("{}: none of the {} checkpoints verifies",
                                    CheckpointsDir(path).string(), all.size()));
}

void CheckCheckpointModel(const TrainingCheckpoint& ck, const model::ModelConfig& run_model,
                          const fs::path& dir) {
  const nlohmann::json saved = nlohmann::json::parse(ck.model.ToJson());
  const nlohmann::json want = nlohmann::json::parse(run_model.ToJson());
  if (saved == want) return;
  std::string diff;
  for (auto it = want.begin(); it != want.end(); ++it) {
    const nlohmann::json s = saved.value(it.key(), nlohmann::json());
    if (s != *it) {
      diff += fmt::format("{}{} {} (config) vs {} (checkpoint)", diff.empty() ? "" : ", ", it.key(),
                          it->dump(), s.dump());
    }
  }
  throw CheckpointError(
      fmt::format("{}: the checkpoint's model does not match the run's config: {}; resume with the "
                  "config the run was started with",
                  dir.string(), diff));
}

}  // namespace srmt::learner
