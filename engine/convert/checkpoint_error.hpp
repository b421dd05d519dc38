#pragma once
#include <stdexcept>

namespace longstream::convert {

// Any problem reading or converting a PyTorch checkpoint; the message is one line that
// names the file and the problem.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace longstream::convert
