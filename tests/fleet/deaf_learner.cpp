// srmt_learner with one fault: its trajectory reader goes deaf `SECONDS` after it is made
// (DdsChunkSource::DeafenAfter), as a reader whose transport port went bad does. The fleet
// test DeafLearnerHealsItself runs it to see the learner heal itself.
// Usage: fleet_deaf_learner SECONDS [srmt_learner flags...]
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "learner/fleet/learner_command.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: fleet_deaf_learner SECONDS [srmt_learner flags...]\n");
    return 2;
  }
  const double after_s = std::atof(argv[1]);
  srmt::learner::LearnerCommandHooks hooks;
  hooks.on_chunk_source = [after_s](srmt::learner::DdsChunkSource& chunks) {
    spdlog::warn("fault injected: the trajectory reader goes deaf {} s in", after_s);
    chunks.DeafenAfter(std::chrono::milliseconds(int64_t(after_s * 1000)));
  };
  std::vector<char*> args = {argv[0]};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  return srmt::learner::LearnerCommand(int(args.size()), args.data(), hooks);
}
