#include "graph/workgroups.hpp"

#include <stdexcept>

namespace longstream::graph {

void split_groups(uint64_t invocations, uint32_t workgroup_size, uint32_t groups[3]) {
  uint64_t n = (invocations + workgroup_size - 1) / workgroup_size;
  if (n == 0) n = 1;
  const uint64_t kMaxX = 65535;
  if (n <= kMaxX) {
    groups[0] = static_cast<uint32_t>(n);
    groups[1] = 1;
  } else {
    groups[0] = static_cast<uint32_t>(kMaxX);
    groups[1] = static_cast<uint32_t>((n + kMaxX - 1) / kMaxX);
    if (groups[1] > kMaxX) throw std::length_error("dispatch too large");
  }
  groups[2] = 1;
}

}  // namespace longstream::graph
