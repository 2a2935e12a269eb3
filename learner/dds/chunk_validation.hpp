// The learner's check of every trajectory chunk that arrives over DDS, before anything reads
// its arrays: a malformed or hostile sample is refused with a reason, never trusted.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "common/rollout/trajectory.hpp"
#include "common/transport/messages.hpp"

namespace srmt::learner {

// What a chunk of this experiment must look like (T, A, C, m, H, L, N of the model and config).
struct ChunkExpectation {
  std::string experiment;
  rollout::ChunkShape shape;
};

// Why a chunk was refused; kOk for a sound one.
enum class ChunkFault {
  kOk,
  kExperiment,     // another experiment's chunk
  kHeader,         // negative worker, env, sequence or weights version; env or sequence too large
  kShape,          // T, A, obs_shape, H, L, S or N differ from the expectation
  kSize,           // an array's length does not match the shape
  kNonFinite,      // NaN or infinity in a float array
  kRange,          // a finite float outside its field's range (learner/core/value_ranges.hpp)
  kAction,         // an action outside [0, N)
  kFlag,           // a first_step/done/time_out/valid byte other than 0 or 1
  kLogProb,        // a log-probability above 0
  kFutureVersion,  // weights newer than the learner's own
  kCount_,
};

const char* ChunkFaultName(ChunkFault fault);

struct ChunkVerdict {
  ChunkFault fault = ChunkFault::kOk;
  std::string detail;  // what exactly was wrong (field, index, value)
  bool ok() const { return fault == ChunkFault::kOk; }
};

// Checks, in this order: experiment, header, shape, every array's size, flags, actions,
// finite floats, log-probabilities, value ranges, and that weights_version <= learner_version.
// Reads nothing out of bounds whatever the message holds.
ChunkVerdict ValidateChunk(const transport::TrajectoryMessage& chunk,
                           const ChunkExpectation& expected, int64_t learner_version);

}  // namespace srmt::learner
