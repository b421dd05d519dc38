#include "engine/model/dense_heads.hpp"

#include <stdexcept>

namespace longstream::model {

DenseOutputs build_dense_heads(GraphBuilder&, const FrameGeometry&, const AggregatorOutput&, int64_t,
                               const graph::Tensor&) {
  throw std::logic_error("dense heads are not built yet");
}

}  // namespace longstream::model
