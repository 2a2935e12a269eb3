// The error every checkpoint I/O failure throws: it names the file and what went wrong.
#pragma once

#include <stdexcept>

namespace srmt::checkpoint {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace srmt::checkpoint
