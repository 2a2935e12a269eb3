// srmt_learner as a function: the program's command line (flags, --resume, the config), MPI
// ranks (rank 0 is the learner the fleet sees), signals, the run and its closing line. The
// program's main calls it; a test's program calls it with hooks (faults injected into the
// running learner) instead of the product reading fault switches from the environment.
#pragma once

#include <functional>

#include "learner/dds/dds_learner_seam.hpp"

namespace srmt::learner {

struct LearnerCommandHooks {
  // Called with the trajectory chunk source once it exists, before training (a test deafens it).
  std::function<void(DdsChunkSource&)> on_chunk_source;
};

// Returns the process's exit status (0; 1 on an error; 2 on a usage error; CLI11's codes for
// bad flags).
int LearnerCommand(int argc, char** argv, const LearnerCommandHooks& hooks = {});

}  // namespace srmt::learner
